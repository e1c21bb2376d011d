"""The paper's integral law (25)-(26) written out in Python, independently of the
controller FMU's C core (``fmu/src/controller``), which is what the harness runs: the
reference the tests hold the core against (tests/test_controller.py, test_control.py,
test_libcosim.py).  It was the harness's own Python law until the law moved into C.

How the window is computed (O(1) per point, and no drift): the samples' cubic Hermite
interpolant (values ``theta``, slopes ``omega``), its exact integral over each whole
interval in a compensated running sum re-anchored with ``math.fsum`` every 256 points
(:class:`harness.control.schedule.TrailingWindow`), plus the exact partial integral where
the window edge ``t - T`` falls between samples; ``theta_r`` a step, integrated
analytically (:class:`harness.control.HeadingReference`); before the first sample the
sleigh is at rest.  The rate and acceleration handed to the plant::

    dT_I/dt   = -K_I [(theta(t) - theta_r(t)) - (theta(t-T) - theta_r(t-T))]
    d2T_I/dt2 = -K_I [omega(t) - omega(t-T)]
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from harness.control.base import TorqueCommand
from harness.control.integral import HeadingReference
from harness.control.schedule import HermiteHistory, TrailingWindow

__all__ = ["ControlSample", "IntegralLawReference", "HeadingReference"]


@dataclass(frozen=True)
class ControlSample:
    """The integral controller's output at one communication point.

    Attributes:
        integral_torque: ``T_I = -K_I e_theta`` [N m] (26).
        integral_torque_rate: dT_I/dt [N m/s] over the coming step.
        integral_torque_accel: d2T_I/dt2 [N m/s^2] at the point.
        heading_error_integral: ``e_theta`` (25) [rad s].
        period_mean_heading: (1/T) int_{t-T}^{t} theta dt [rad] (trailing period mean).
    """

    integral_torque: float
    integral_torque_rate: float
    integral_torque_accel: float
    heading_error_integral: float
    period_mean_heading: float


class IntegralLawReference:
    """The sliding-window integral controller (25)-(26) in Python, fed one sample per
    communication point: the tests' reference for the controller FMU's C core.

    A Controller (:func:`harness.simulation.loop.run_closed_loop`): :meth:`command` reads ``theta`` and ``omega``
    from the plant's outputs and returns ``T_I`` with its rate and acceleration;
    :meth:`observations` gives the period-mean heading and ``T_I`` of the last command.
    Mutable by nature (it keeps the sample history); :meth:`reset` empties it.
    """

    def __init__(self, gain: float, window: float, reference: HeadingReference) -> None:
        """gain: ``K_I`` [N m/(rad s)]; window: ``T`` [s]; reference: ``theta_r``."""
        self.gain = float(gain)
        self.window = float(window)
        self.reference = reference
        self.reset()

    def reset(self) -> None:
        """Forget the sample history (a new run from rest)."""
        self.history = HermiteHistory()
        self._trailing = TrailingWindow(self.history, self.window)
        self.last: ControlSample | None = None

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        """``T_I`` at ``t`` [s] and its derivatives over the coming ``step`` [s] (26)."""
        sample = self.update(t, outputs["theta"], outputs["omega"], step)
        self.last = sample
        return TorqueCommand(sample.integral_torque, sample.integral_torque_rate,
                             sample.integral_torque_accel)

    def observations(self) -> dict[str, float]:
        """``theta_mean`` [rad] (the window mean) and ``integral_torque`` [N m] of the last
        :meth:`command`."""
        sample = self.last
        if sample is None:
            return {"theta_mean": math.nan, "integral_torque": math.nan}
        return {"theta_mean": sample.period_mean_heading, "integral_torque": sample.integral_torque}

    def update(self, time: float, theta: float, omega: float, next_step: float) -> ControlSample:
        """Store ``theta``, ``omega = dtheta/dt`` at ``time`` [s] and return the controller output.

        ``next_step`` [s] is the length of the coming communication step; the reference is
        evaluated in its middle so that ``dT_I/dt`` is the one valid over the whole step
        (the communication grid has a point at every jump of theta_r(t) and theta_r(t - T)).
        """
        history = self.history
        history.append(time, theta, omega)
        start = time - self.window
        heading_integral, k = self._trailing.integral()
        error = heading_integral - self.reference.integral(start, time)
        if k < 0:  # the window starts before the first sample: the sleigh was at rest
            value_at_start, slope_at_start = history._values[0], 0.0
        else:
            value_at_start = history._value_on(k, start)
            slope_at_start = history._slope_on(k, start)
        middle = 0.5 * next_step
        rate = -self.gain * ((theta - self.reference.value(time + middle))
                             - (value_at_start - self.reference.value(start + middle)))
        accel = -self.gain * (omega - slope_at_start)
        return ControlSample(integral_torque=-self.gain * error, integral_torque_rate=rate,
                             integral_torque_accel=accel, heading_error_integral=error,
                             period_mean_heading=heading_integral / self.window)
