"""The controller interface every closed loop uses: :class:`TorqueCommand` and the
:class:`Controller` protocol, plus the two generic controllers (:class:`ZeroTorque`,
:class:`SumOfControllers`).

A controller is asked once per communication point by
:func:`harness.simulation.run_closed_loop`:

    command = controller.command(t, outputs, step)

``outputs`` maps the FMU's output names (``u, omega, theta, x, y, phi, phi_dot,
kinetic_energy, constraint_force``, SI units) to their values at ``t`` [s]; ``step`` [s] is
the communication step about to be taken (0 at the last point).  The command is the torque
on the sleigh from the rotor, ``tau = -I_r phi''`` [N m], with its first and second time
derivatives at ``t``, which an FMI 2.0 plant integrates as a Taylor polynomial over the step.

A controller may also define ``observations() -> Mapping[str, float]`` (signals worth
recording, e.g. the period-mean heading); ``run_closed_loop`` records them at every point.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Protocol, Sequence, runtime_checkable

from ..errors import ControllerError

__all__ = ["TorqueCommand", "Controller", "ZeroTorque", "SumOfControllers", "observations_of",
           "checked_command"]


@dataclass(frozen=True)
class TorqueCommand:
    """Torque on the sleigh from the rotor at ``t``: ``value`` [N m], ``rate`` [N m/s],
    ``accel`` [N m/s^2]."""

    value: float
    rate: float = 0.0
    accel: float = 0.0

    def __add__(self, other: "TorqueCommand") -> "TorqueCommand":
        return TorqueCommand(self.value + other.value, self.rate + other.rate,
                             self.accel + other.accel)


def checked_command(result: object, who: str) -> TorqueCommand:
    """``result`` if it is a :class:`TorqueCommand`; else a :class:`ControllerError` naming
    ``who`` (the controller) and the type it returned (a bare float, a tuple, None)."""
    if type(result) is TorqueCommand or isinstance(result, TorqueCommand):
        return result
    shown = repr(result)
    shown = shown if len(shown) <= 40 else shown[:37] + "..."
    raise ControllerError(f"{who}: command() returned {type(result).__name__} {shown}, not a "
                          "TorqueCommand (return harness.TorqueCommand(value, rate, accel): "
                          "N m, N m/s, N m/s^2; rate and accel default to 0)")


@runtime_checkable
class Controller(Protocol):
    """Anything with ``reset()`` and ``command(t, outputs, step) -> TorqueCommand``."""

    def reset(self) -> None:
        """Forget everything from a previous run (called by run_closed_loop before t = 0)."""

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        """The torque at ``t`` [s] from the plant's ``outputs`` at ``t``, valid over the
        coming ``step`` [s]."""


class ZeroTorque:
    """No external torque (the FMU's built-in forcing, if any, acts alone)."""

    def reset(self) -> None:
        pass

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        return TorqueCommand(0.0)


def observations_of(controller: object) -> Mapping[str, float]:
    """The controller's ``observations()``, or an empty mapping if it has none."""
    observe = getattr(controller, "observations", None)
    return observe() if callable(observe) else {}


class SumOfControllers:
    """The sum of several controllers' torques (e.g. feedforward + heading control, the
    paper's (26)).  Its observations are the union of its parts' (later parts win on a
    shared name)."""

    def __init__(self, parts: Sequence[Controller]) -> None:
        self.parts = tuple(parts)
        if not self.parts:
            raise ControllerError("SumOfControllers needs at least one controller")
        self._observers = tuple(getattr(part, "observations") for part in self.parts
                                if callable(getattr(part, "observations", None)))

    def reset(self) -> None:
        for part in self.parts:
            part.reset()

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        commands = [part.command(t, outputs, step) for part in self.parts]
        for part, command in zip(self.parts, commands):
            if type(command) is not TorqueCommand:
                checked_command(command, type(part).__name__)
        value, rate, accel = commands[0].value, commands[0].rate, commands[0].accel
        for command in commands[1:]:
            value, rate, accel = value + command.value, rate + command.rate, accel + command.accel
        return TorqueCommand(value, rate, accel)

    def observations(self) -> dict[str, float]:
        merged: dict[str, float] = {}
        for observe in self._observers:
            merged.update(observe())
        return merged
