"""A proportional-derivative law on the period-mean heading (beyond the paper's (25)-(26)).

SI units: time [s], angles [rad], torques [N m]; ``kp`` [N m/rad], ``kd`` [N m s/rad].

    T_I = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-torque_limit)

with ``theta_bar``, ``omega_bar`` the trailing period means.  Like the integral law, it acts
on period means only, so on the limit cycle with the right mean heading it is zero: the fast
oscillation is left to the feedforward.  The rate handed to the plant is the exact derivative
of the unsaturated law at ``t`` (``d theta_bar/dt = omega_bar``, ``d omega_bar/dt =
(omega(t) - omega(t-T))/T``), 0 while saturated; the acceleration is the ``kp`` part of the
second derivative (``omega'`` is not measured).

The law with a reference schedule or waypoints exists once, in the controller FMU's C core:
:func:`PDHeadingController` returns a :class:`~harness.control.ControllerCore` with law
``pd``.  :func:`pd_torque` is the one Python form of the formula, for the ``[path]``
follower (:mod:`harness.motion.guidance`), whose ``theta_r`` comes from a projection on the
path at every point, whose ``omega_bar`` is shifted by the curvature's ``omega_ff`` and whose
torque has the bias ``T_ff`` added: the C core would need a heading-reference input, a rate
offset and a bias input (new FMU variables) to serve it.
"""
from __future__ import annotations

import math
from typing import Mapping

from .. import defaults
from ..errors import ControllerError
from .base import TorqueCommand, checked_command
from .schedule import MeanState, ReferenceSchedule

__all__ = ["PDHeadingController", "SaturatedHeading", "saturate", "check_gains", "pd_torque"]


def check_gains(torque_limit: float, **gains: float) -> None:
    for name, value in gains.items():
        if not (math.isfinite(value) and value >= 0.0):
            raise ControllerError(f"{name} must be a finite number >= 0, got {value!r}")
    if math.isnan(torque_limit) or torque_limit <= 0.0:
        raise ControllerError(f"torque_limit must be > 0 N m (inf for none), got {torque_limit!r}")


def saturate(value: float, rate: float, accel: float, limit: float) -> TorqueCommand:
    """The command clipped to ``+-limit`` (rate and acceleration 0 while clipped)."""
    if value > limit:
        return TorqueCommand(limit)
    if value < -limit:
        return TorqueCommand(-limit)
    return TorqueCommand(value, rate, accel)


def pd_torque(mean: MeanState, theta_r: float, kp: float, kd: float,
              theta_r_rate: float = 0.0) -> TorqueCommand:
    """The unsaturated PD torque ``-kp (theta_bar - theta_r) - kd omega_bar`` [N m] of the
    means ``mean`` and the reference ``theta_r`` [rad] (rate ``theta_r_rate`` [rad/s]), with
    its rate and the ``kp`` part of its acceleration (see the module notes)."""
    value = -kp * (mean.theta - theta_r) - kd * mean.omega
    rate = -kp * (mean.omega - theta_r_rate) - kd * mean.omega_rate
    return TorqueCommand(value, rate, -kp * mean.omega_rate)


def PDHeadingController(kp: float, kd: float, window: float, reference: ReferenceSchedule,
                        wheel_offset: float, torque_limit: float = math.inf, *,
                        communication_step: float = defaults.COMMUNICATION_STEP,
                        stop_time: float = 1.0e9):
    """``T_I = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-torque_limit)`` over the
    trailing window ``window`` T [s] with ``theta_r`` the steps of ``reference``: a
    :class:`~harness.control.ControllerCore` with law ``pd`` (no feedforward), the C core's
    law.  ``wheel_offset`` b [m] gives the slopes of x, y (its ``x_mean``, ``y_mean``);
    ``communication_step`` [s] and ``stop_time`` [s]: the grid its output derivatives
    assume (the PD law's own rate does not depend on them)."""
    from .core import ControllerCore

    check_gains(float(torque_limit), kp=float(kp), kd=float(kd))
    return ControllerCore(law="pd", forcing_amplitude=0.0, forcing_frequency=2.0 * math.pi / window,
                          communication_step=communication_step, stop_time=stop_time,
                          kp=kp, kd=kd, torque_limit=torque_limit,
                          schedule=list(zip(reference.times, reference.values)),
                          wheel_offset=wheel_offset)


class SaturatedHeading:
    """Any heading Controller with its torque clipped to ``+-torque_limit`` [N m]; observes
    ``heading_torque`` (the clipped T_I) besides the inner controller's observations."""

    def __init__(self, inner, torque_limit: float) -> None:
        check_gains(float(torque_limit))
        self.inner = inner
        self.torque_limit = float(torque_limit)
        self._last = 0.0

    def reset(self) -> None:
        self.inner.reset()
        self._last = 0.0

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        raw = self.inner.command(t, outputs, step)
        if type(raw) is not TorqueCommand:
            raw = checked_command(raw, type(self.inner).__name__)
        command = raw if math.isinf(self.torque_limit) else saturate(
            raw.value, raw.rate, raw.accel, self.torque_limit)
        self._last = command.value
        return command

    def observations(self) -> dict[str, float]:
        from .base import observations_of

        merged = dict(observations_of(self.inner))
        merged["heading_torque"] = self._last
        return merged
