"""The built-in laws of the scenario format run by the controller FMU's C core.

:class:`ControllerCore` is a :class:`~harness.control.Controller` for
:func:`harness.simulation.run_closed_loop` that drives the controller FMU (FMI 2.0,
``fmu/src/controller/controller_core.c``) through fmpy with preallocated ctypes arrays
(:class:`harness.system.slave.Fmi2Slave`): at each communication point ``t`` it sets the
inputs ``theta, omega, x, y, u`` from the plant's outputs, reads ``tau`` [N m] with its
output derivatives [N m/s, N m/s^2] and the observed signals, and takes the FMU's step
``fmi2DoStep(t, step)`` (none at the last point).  So every built-in law -- ``integral``
(25)-(26), ``pd``, ``none``, the torque limit, a reference schedule (<= 16 steps),
waypoints (<= 64), the speed loop, the torque noise (splitmix64 and Box-Muller) and the
feedforward ``A sin(Omega t)`` -- exists once, in C, and the Python engine and the FMU run
in any FMI tool give the same numbers bit for bit (the same binary, the same arithmetic).

The FMU's output derivatives assume the harness's grid (multiples of ``communication_step``
with the law's breakpoints, ending at the stop time): :func:`core_breakpoints` gives those
breakpoints, and the scenario's grid is built from them.

Why the FMU through ctypes rather than a separate library: it is bit-identical with the FMU
by construction (there is no second build of the core to drift), needs nothing beyond the
packaged FMU, and costs a few microseconds a step (four C calls).
"""
from __future__ import annotations

import math
import weakref
from ctypes import POINTER, c_double, c_int, c_size_t, c_uint, c_void_p
from pathlib import Path
from typing import Mapping, Sequence

from .. import defaults
from ..errors import ControllerError, HarnessError
from .base import TorqueCommand

__all__ = ["ControllerCore", "core_breakpoints", "assumed_breakpoints", "MAX_SCHEDULE_STEPS", "MAX_WAYPOINTS"]

#: The controller FMU's capacities (fmu/src/controller/controller_parameters.h).
MAX_SCHEDULE_STEPS = defaults.CONTROLLER_SCHEDULE_MAX
MAX_WAYPOINTS = defaults.CONTROLLER_WAYPOINT_MAX
_LAWS = {"none": 0, "integral": 1, "pd": 2}
_INPUTS = ("theta", "omega", "x", "y", "u")
_OUTPUTS = ("tau", "theta_mean", "heading_torque", "theta_reference", "feedforward_torque",
            "noise_torque", "amplitude", "x_mean", "y_mean")


def core_breakpoints(law: str, schedule: Sequence[Sequence[float]] | None, period: float,
                     duration: float, speed_loop: bool, waypoints: bool) -> list[float]:
    """The grid's breakpoints [s] the controller FMU assumes (controller_coming_step): law
    ``integral`` each schedule step after the first and one period ``T`` later, ``pd`` each
    step, ``none`` and waypoints none; the speed loop's ``k T`` (``k >= 1``, before
    ``duration``)."""
    points: list[float] = []
    if not waypoints and law != "none" and schedule:
        for t, _ in list(schedule)[1:]:
            points += [float(t), float(t) + period] if law == "integral" else [float(t)]
    if speed_loop:
        points += [k * period for k in range(1, int(duration / period) + 1)]
    return sorted(points)


def assumed_breakpoints(values: Mapping[str, float | int], duration: float) -> list[float]:
    """The breakpoints [s] the controller FMU with the parameter ``values`` (name -> value,
    as an SSP binds them; missing names take the FMU's defaults) assumes in its grid
    (``controller_coming_step``): :func:`core_breakpoints` of its law, schedule (or, with
    ``schedule_count`` 0, the turn's step at ``turn_time``), waypoints and speed loop."""
    law = {0: "none", 1: "integral", 2: "pd"}.get(int(values.get("law", 1)), "none")
    frequency = float(values.get("forcing_frequency", defaults.FORCING_FREQUENCY))
    count = int(values.get("schedule_count", 0))
    if count > 0:
        schedule = [(float(values.get(f"schedule_time[{i}]", i - 1)),
                     float(values.get(f"schedule_heading[{i}]", 0.0))) for i in range(1, count + 1)]
    else:
        schedule = [(0.0, 0.0), (float(values.get("turn_time", defaults.TURN_TIME)), 0.0)]
    return [b for b in core_breakpoints(law, schedule, 2.0 * math.pi / frequency, duration,
                                        float(values.get("speed_gain", 0.0)) > 0.0,
                                        int(values.get("waypoint_count", 0)) > 0)
            if 0.0 < b < duration]


class ControllerCore:
    """A built-in law on the controller FMU (a Controller; see the module notes).

    ``law``: ``"none"``, ``"integral"`` or ``"pd"``; ``schedule``: ``(t_i [s], theta_i
    [rad])`` steps (<= 16; None: theta_r = 0); ``waypoints``: ``(x, y)`` [m] (<= 64; law
    ``pd``); ``forcing_amplitude`` A [N m], ``forcing_frequency`` Omega [rad/s];
    ``speed_gain`` [N s] > 0 turns the speed loop on (``target_vnet`` [m/s],
    ``speed_start`` [s]); ``torque_noise`` [N m] with ``seed``; ``wheel_offset`` b [m] (the
    slopes (4)-(5) of x, y); ``observed``: the signals :meth:`observations` reports (default:
    those of the law); ``communication_step`` h [s] and ``stop_time`` [s]: the grid the
    output derivatives assume.  ``reached_times``: the times [s] the waypoints were reached.
    """

    def __init__(self, *, law: str, forcing_amplitude: float, forcing_frequency: float,
                 communication_step: float, stop_time: float, ki: float = 0.0,
                 kp: float = 0.0, kd: float = 0.0, torque_limit: float = math.inf,
                 schedule: Sequence[Sequence[float]] | None = None,
                 waypoints: Sequence[Sequence[float]] | None = None,
                 acceptance_radius: float = 1.0, wheel_offset: float = 1.0,
                 speed_gain: float = 0.0, speed_start: float = 0.0, target_vnet: float = 1.0,
                 torque_noise: float = 0.0, seed: int = 0,
                 observed: Sequence[str] | None = None,
                 fmu_path: str | Path | None = None) -> None:
        if law not in _LAWS:
            raise ControllerError(f"the controller core has no law {law!r} (none, integral, pd)")
        schedule = [tuple(map(float, p)) for p in (schedule or ())]
        waypoints = [tuple(map(float, p)) for p in (waypoints or ())]
        if len(schedule) > MAX_SCHEDULE_STEPS:
            raise ControllerError(f"a reference of {len(schedule)} steps is longer than the "
                                  f"controller's {MAX_SCHEDULE_STEPS}")
        if len(waypoints) > MAX_WAYPOINTS:
            raise ControllerError(f"{len(waypoints)} waypoints are more than the controller's "
                                  f"{MAX_WAYPOINTS}")
        self.law, self.waypoints = law, waypoints
        self.stop_time = float(stop_time)
        values: dict[str, float | int] = {
            "law": _LAWS[law], "forcing_amplitude": forcing_amplitude,
            "forcing_frequency": forcing_frequency, "forcing_phase": 0.0, "ki": ki, "kp": kp,
            "kd": kd, "torque_limit": torque_limit, "communication_step": communication_step,
            "torque_noise": torque_noise, "seed": int(seed), "speed_gain": speed_gain,
            "speed_start": speed_start, "target_vnet": target_vnet,
            "acceptance_radius": acceptance_radius, "wheel_offset": wheel_offset,
            "schedule_count": len(schedule) if law != "none" and not waypoints else 0,
            "waypoint_count": len(waypoints)}
        if values["schedule_count"]:
            for i, (t, heading) in enumerate(schedule):
                values[f"schedule_time[{i + 1}]"] = t
                values[f"schedule_heading[{i + 1}]"] = heading
        for i, (x, y) in enumerate(waypoints):
            values[f"waypoint_x[{i + 1}]"] = x
            values[f"waypoint_y[{i + 1}]"] = y
        self._start(values, observed, fmu_path)

    @classmethod
    def of_parameters(cls, values: Mapping[str, float | int], *, stop_time: float,
                      observed: Sequence[str] | None = None,
                      fmu_path: str | Path | None = None) -> "ControllerCore":
        """The core with the controller FMU's parameter ``values`` as they are (name ->
        value, e.g. :func:`harness.simulation.turn.controller_values` or an SSP's bound
        values; missing names keep the FMU's defaults), run to ``stop_time`` [s]."""
        core = cls.__new__(cls)
        code = int(values.get("law", 1))
        if code not in _LAWS.values():
            raise ControllerError(f"the controller core has no law {code!r} (0, 1, 2)")
        core.law = next(name for name, number in _LAWS.items() if number == code)
        count = int(values.get("waypoint_count", 0))
        core.waypoints = [(float(values[f"waypoint_x[{i}]"]), float(values[f"waypoint_y[{i}]"]))
                          for i in range(1, count + 1)]
        core.stop_time = float(stop_time)
        core._start(dict(values), observed, fmu_path)
        return core

    def _start(self, values: dict[str, float | int], observed: Sequence[str] | None,
               fmu_path) -> None:
        self._values = values
        #: the observed signals: those the law has (as the former Python laws reported), or
        #: the ``observed`` given
        chosen, observed = observed, ["theta_mean", "x_mean", "y_mean", "feedforward_torque"]
        if self.law != "none":
            observed += ["heading_torque"]
        if self.law == "pd":
            observed += ["theta_reference"]
        if float(values.get("speed_gain", 0.0)) > 0.0:
            observed += ["amplitude"]
        if float(values.get("torque_noise", 0.0)) > 0.0:
            observed += ["noise_torque"]
        if chosen is not None:
            observed = list(chosen)
        unknown = [name for name in observed if name not in _OUTPUTS]
        if unknown:
            raise ControllerError(f"the controller core has no output {unknown[0]!r}")
        self._observed = [(name, _OUTPUTS.index(name)) for name in observed]
        self._open(fmu_path)
        self._initialized = False
        self.reset()

    @property
    def parameters(self) -> dict[str, float | int]:
        """The controller FMU's parameter values of this law (name -> value): what the core
        sets before initialisation, and what an SSP export binds (one place)."""
        return dict(self._values)

    def _open(self, fmu_path) -> None:
        from ..native.master import default_controller_path
        from ..system.slave import Fmi2Slave

        path = Path(fmu_path) if fmu_path is not None else default_controller_path()
        if not path.is_file():
            raise ControllerError(f"the controller FMU {path} is missing (./build.sh builds it)")
        try:
            self.slave = Fmi2Slave(path, "controller")
        except HarnessError as exc:
            raise ControllerError(str(exc)) from None
        slave = self.slave
        # the instance is freed with the controller (or by close())
        self._release = weakref.finalize(self, slave.close)
        self._in_vr, self._out_vr = slave.vrs(_INPUTS), slave.vrs(_OUTPUTS)
        self._in = (c_double * len(_INPUTS))()
        self._out = (c_double * len(_OUTPUTS))()
        self._tau_vr = slave.vrs(["tau", "tau"])
        self._orders = (c_int * 2)(1, 2)
        self._derivatives = (c_double * 2)()
        get_integer = slave.fmu.dll["fmi2GetInteger"]
        get_integer.argtypes = (c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int))
        get_integer.restype = c_int
        self._get_integer = get_integer
        self._reached_vr = slave.vrs(["waypoints_reached"])
        self._reached = (c_int * 1)()

    def reset(self) -> None:
        try:
            if self._initialized:
                self.slave.fmu.reset()   # fmi2Reset: back to instantiated
            self.slave.initialize(0.0, self.stop_time, self._values)
        except HarnessError as exc:
            raise ControllerError(f"the controller core refused the law: {exc}") from None
        except Exception as exc:   # fmpy's FMICallException of fmi2Reset
            raise ControllerError(f"the controller core: {exc}") from None
        self._initialized = True
        self.reached_times: list[float] = []
        self._last: dict[str, float] = {}

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        slave, values = self.slave, self._in
        values[0], values[1], values[2], values[3], values[4] = (
            outputs["theta"], outputs["omega"], outputs["x"], outputs["y"], outputs["u"])
        try:
            slave.set_reals(self._in_vr, values)
            slave.get_reals(self._out_vr, self._out)
            slave.get_output_derivatives(self._tau_vr, self._orders, self._derivatives)
            if self.waypoints:
                if self._get_integer(slave._c, self._reached_vr, 1, self._reached) >= 2:
                    raise slave._fail("fmi2GetInteger")
                while len(self.reached_times) < self._reached[0]:
                    self.reached_times.append(float(t))
            if step > 0.0:
                slave.do_step(t, step)
        except HarnessError as exc:
            raise ControllerError(f"the controller core at t = {t!r} s: {exc}") from None
        out = self._out
        self._last = {name: out[i] for name, i in self._observed}
        if self.waypoints:
            self._last["waypoint_index"] = float(self._reached[0])
        return TorqueCommand(out[0], self._derivatives[0], self._derivatives[1])

    def observations(self) -> dict[str, float]:
        """The FMU's period means ``theta_mean`` [rad], ``x_mean``, ``y_mean`` [m] (every
        law), ``feedforward_torque`` and, as the law has them, ``heading_torque``,
        ``theta_reference``, ``amplitude``, ``noise_torque``, ``waypoint_index``."""
        return dict(self._last)

    def close(self) -> None:
        """Free the FMU instance now (else when the controller is collected)."""
        self._release()
