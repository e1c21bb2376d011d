"""Integral control of the sleigh's average heading, driving the FMU (paper Section 6).

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Section 6, equations (25)-(26), Figs. 7-8.
SI units: time [s], angles [rad], torques [N m], ``K_I`` [N m/(rad s)].

Control law (26) with the sliding-window error (25)::

    e_theta(t) = int_{t-T}^{t} (theta(s) - theta_r(s)) ds,      T = 2 pi / Omega
    T_I(t)     = -K_I e_theta(t)
    tau(t)     = A sin(Omega t) + T_I(t)          (tau = -I_r phi'')

``A`` is the feedforward amplitude of Section 5 (:func:`harness.analysis.feedforward.solve_feedforward`,
negative branch, ``A = -1.1403`` for ``v_net = 0.2``, ``Omega = 1``).

How the window is computed (O(1) per point, and no drift):
  * the FMU's ``theta`` and ``omega = dtheta/dt`` are stored at every communication point;
    between points ``theta`` is the cubic Hermite interpolant of those values and slopes
    (error O(h^4) locally, exact for cubics);
  * the window integral is the exact integral of the interpolant over each whole interval,
    ``h (th_a + th_b)/2 + h^2 (w_a - w_b)/12``, kept as a running compensated (Neumaier)
    sum that is re-anchored from the stored samples with ``math.fsum`` every 256 points
    (:class:`TrailingWindow`), plus the exact partial integral of the interval where the
    window edge ``t - T`` falls between samples; it agrees with the full correctly
    rounded recomputation (:meth:`HermiteHistory.integral`) to ~1e-15 relative;
  * ``theta_r`` is a step, integrated analytically; the reference's jump and its echo one
    window later (``t_turn + T``) are inserted as communication points so that no step
    straddles a kink of ``T_I``;
  * before the first sample the sleigh is at rest: ``theta`` is held at its initial value.

The torque handed to the FMU at each communication point is the total ``tau`` with its
first two derivatives (``fmi2SetRealInputDerivatives``): for the sinusoid the derivatives
of the quadratic through ``t, t + h/2, t + h`` (O(h^5) per step), for ``T_I`` the exact
ones obtained from the samples::

    dT_I/dt   = -K_I [(theta(t) - theta_r(t)) - (theta(t-T) - theta_r(t-T))]
    d2T_I/dt2 = -K_I [omega(t) - omega(t-T)]

The FMU therefore integrates ``T_I``'s Taylor polynomial over the step (a local O(h^3)
torque error; the controller itself is recomputed from the true samples at every point).
Choice of the default communication step, 0.05 s (126 samples per window): against the
continuous-time loop (a DOP853 method-of-steps solution, rel 1e-13) the period-mean
heading is off by at most 1.4e-8 rad at h = 0.05 s and 1.3e-10 rad at 0.01 s (O(h^3),
the extrapolation of T_I; the FMU's integrator tolerance does not matter at this level);
between h = 0.1 s and 0.01 s the final heading changes by 5e-9 rad, v_net by 5e-8 m/s
and the settling time by 6e-5 s.  0.05 s keeps the 300 s run at ~0.1 s of wall time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


from typing import Mapping

from .. import defaults
from .base import TorqueCommand
from .schedule import HermiteHistory, TrailingWindow

__all__ = ["HermiteHistory", "TrailingWindow", "HeadingReference", "ControlSample",
           "IntegralHeadingController"]


@dataclass(frozen=True)
class HeadingReference:
    """The step reference of Section 6.2: ``theta_r = before`` for t < switch_time, else ``after`` [rad]."""

    before: float = defaults.HEADING_BEFORE
    after: float = defaults.HEADING_AFTER
    switch_time: float = defaults.TURN_TIME

    def value(self, time: float) -> float:
        """theta_r(time) [rad] (right-continuous at the switch)."""
        return self.after if time >= self.switch_time else self.before

    def integral(self, start: float, end: float) -> float:
        """int_start^end theta_r dt [rad s], exactly."""
        return self.before * (end - start) + (self.after - self.before) * max(
            0.0, end - max(start, self.switch_time))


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


class IntegralHeadingController:
    """The sliding-window integral controller (25)-(26), fed one sample per communication point.

    A :class:`~harness.control.Controller`: :meth:`command` reads ``theta`` and ``omega``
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
