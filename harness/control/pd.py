"""A proportional-derivative law on the period-mean heading (beyond the paper's (25)-(26)).

SI units: time [s], angles [rad], torques [N m]; ``kp`` [N m/rad], ``kd`` [N m s/rad].

    T_I = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-torque_limit)

with ``theta_bar``, ``omega_bar`` the trailing period means of
:mod:`harness.control.schedule` and ``theta_r`` a :class:`ReferenceSchedule`.  Like the
integral law, it acts on period means only, so on the limit cycle with the right mean heading
it is zero: the fast oscillation is left to the feedforward.  The rate handed to the plant is
the exact derivative of the unsaturated law at ``t`` (``d theta_bar/dt = omega_bar``,
``d omega_bar/dt = (omega(t) - omega(t-T))/T``), 0 while saturated; the acceleration is the
``kp`` part of the second derivative (``omega'`` is not measured).
"""
from __future__ import annotations

import math
from typing import Mapping

from ..errors import ControllerError
from .base import TorqueCommand, checked_command
from .schedule import MeanState, PeriodMeans, ReferenceSchedule

__all__ = ["PDHeadingController", "SaturatedHeading", "saturate", "check_gains"]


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


class PDHeadingController:
    """``T_I = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-torque_limit)`` (a Controller)."""

    def __init__(self, kp: float, kd: float, window: float, reference: ReferenceSchedule,
                 wheel_offset: float, torque_limit: float = math.inf) -> None:
        self.kp, self.kd = float(kp), float(kd)
        self.torque_limit = float(torque_limit)
        check_gains(self.torque_limit, kp=self.kp, kd=self.kd)
        self.reference = reference
        self.means = PeriodMeans(window, wheel_offset)
        self._last: dict[str, float] = {}

    def reset(self) -> None:
        self.means.reset()
        self._last = {}

    def law(self, mean: MeanState, theta_r: float, theta_r_rate: float = 0.0) -> TorqueCommand:
        """The saturated PD torque for the means ``mean`` and reference ``theta_r``."""
        value = -self.kp * (mean.theta - theta_r) - self.kd * mean.omega
        rate = -self.kp * (mean.omega - theta_r_rate) - self.kd * mean.omega_rate
        accel = -self.kp * mean.omega_rate
        return saturate(value, rate, accel, self.torque_limit)

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        mean = self.means.update(t, outputs)
        theta_r = self.reference.value(t + 0.5 * step)
        command = self.law(mean, theta_r)
        self._last = {"theta_mean": mean.theta, "theta_reference": theta_r,
                      "heading_torque": command.value}
        return command

    def observations(self) -> dict[str, float]:
        """``theta_mean``, ``theta_reference`` [rad] and ``heading_torque`` T_I [N m]."""
        return dict(self._last)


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
