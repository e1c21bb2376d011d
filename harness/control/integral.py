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

import bisect
import math
from dataclasses import dataclass


from typing import Mapping

from .. import defaults
from ..errors import ControllerError
from .base import TorqueCommand

__all__ = ["HermiteHistory", "TrailingWindow", "HeadingReference", "ControlSample",
           "IntegralHeadingController"]


class HermiteHistory:
    """Samples ``(t_k, f_k, f'_k)`` of a signal and exact integrals of their cubic Hermite interpolant.

    Before the first sample the signal is held at its first value (slope 0: a sleigh at
    rest before the run starts).  Times must increase strictly.  :meth:`integral`
    recomputes from the stored samples (correctly rounded, ``math.fsum``); the controller's
    trailing window uses :class:`TrailingWindow` (O(1) per sample).
    """

    def __init__(self) -> None:
        self._times: list[float] = []
        self._values: list[float] = []
        self._slopes: list[float] = []
        self._interval_integrals: list[float] = []

    def __len__(self) -> int:
        return len(self._times)

    def append(self, time: float, value: float, slope: float) -> None:
        """Store a sample: time [s], value, and its time derivative (value/s)."""
        if self._times:
            if not time > self._times[-1]:
                raise ControllerError(f"sample times must increase: {time!r} after {self._times[-1]!r}")
            h = time - self._times[-1]
            va, sa = self._values[-1], self._slopes[-1]
            self._interval_integrals.append(h * (0.5 * (va + value) + h * (sa - slope) / 12.0))
        self._times.append(float(time))
        self._values.append(float(value))
        self._slopes.append(float(slope))

    # -- the interpolant on interval k = [t_k, t_{k+1}] ---------------------

    def _interval(self, time: float) -> int:
        """Index k of the interval [t_k, t_{k+1}] containing ``time`` (t_0 <= time <= t_last)."""
        k = bisect.bisect_right(self._times, time) - 1
        return min(max(k, 0), len(self._times) - 2)

    def _partial_integral(self, k: int, time: float) -> float:
        """int_{t_k}^{time} of the Hermite cubic on interval k."""
        t0 = self._times[k]
        h = self._times[k + 1] - t0
        s = (time - t0) / h
        s2, s3, s4 = s * s, s * s * s, s * s * s * s
        return h * (self._values[k] * (0.5 * s4 - s3 + s)
                    + h * self._slopes[k] * (0.25 * s4 - 2.0 * s3 / 3.0 + 0.5 * s2)
                    + self._values[k + 1] * (s3 - 0.5 * s4)
                    + h * self._slopes[k + 1] * (0.25 * s4 - s3 / 3.0))

    def _check_range(self, time: float) -> None:
        if not self._times:
            raise ControllerError("no samples stored")
        last = self._times[-1]
        if time > last + 1e-12 * max(1.0, abs(last)):
            raise ControllerError(f"time {time!r} is after the last sample {last!r}")

    def value(self, time: float) -> float:
        """The interpolant at ``time`` (held first value before the first sample)."""
        self._check_range(time)
        if time <= self._times[0] or len(self._times) == 1:
            return self._values[0]
        return self._value_on(self._interval(time), time)

    def _value_on(self, k: int, time: float) -> float:
        """The Hermite cubic of interval k at ``time``."""
        t0 = self._times[k]
        h = self._times[k + 1] - t0
        s = (time - t0) / h
        s2, s3 = s * s, s * s * s
        return (self._values[k] * (2.0 * s3 - 3.0 * s2 + 1.0)
                + h * self._slopes[k] * (s3 - 2.0 * s2 + s)
                + self._values[k + 1] * (3.0 * s2 - 2.0 * s3)
                + h * self._slopes[k + 1] * (s3 - s2))

    def slope(self, time: float) -> float:
        """The interpolant's time derivative at ``time`` (0 before the first sample)."""
        self._check_range(time)
        if time < self._times[0] or len(self._times) == 1:
            return 0.0 if time < self._times[0] else self._slopes[0]
        return self._slope_on(self._interval(time), time)

    def _slope_on(self, k: int, time: float) -> float:
        """The time derivative of the Hermite cubic of interval k at ``time``."""
        t0 = self._times[k]
        h = self._times[k + 1] - t0
        s = (time - t0) / h
        s2 = s * s
        return ((self._values[k] - self._values[k + 1]) * (6.0 * s2 - 6.0 * s) / h
                + self._slopes[k] * (3.0 * s2 - 4.0 * s + 1.0)
                + self._slopes[k + 1] * (3.0 * s2 - 2.0 * s))

    def integral(self, start: float, end: float) -> float:
        """int_start^end of the interpolant (start <= end <= last sample time)."""
        self._check_range(end)
        if end < start:
            raise ControllerError(f"integral bounds reversed: {start!r} > {end!r}")
        first = self._times[0]
        pieces: list[float] = []
        if start < first:
            pieces.append(self._values[0] * (min(end, first) - start))
            start = first
        if end > start:
            ka, kb = self._interval(start), self._interval(end)
            if ka == kb:
                pieces.append(self._partial_integral(kb, end))
                pieces.append(-self._partial_integral(ka, start))
            else:
                pieces.append(self._interval_integrals[ka])
                pieces.append(-self._partial_integral(ka, start))
                pieces.extend(self._interval_integrals[ka + 1:kb])
                pieces.append(self._partial_integral(kb, end))
        return math.fsum(pieces)


class TrailingWindow:
    """``int_{t-W}^{t} f ds`` over a trailing window of fixed length ``W`` [s] of a
    :class:`HermiteHistory`, in O(1) per sample.

    The whole intervals inside the window are kept as a running Neumaier-compensated sum
    (intervals are added as samples arrive and subtracted as the window's start passes
    them); every :data:`REANCHOR_INTERVAL` samples the sum is recomputed from the stored
    interval integrals with ``math.fsum``, so rounding cannot accumulate.  The interval
    containing the window's start contributes its exact partial Hermite integral, found by
    a pointer that only moves forward (no search).  Agrees with
    :meth:`HermiteHistory.integral` (correctly rounded) to ~1e-15 relative.
    """

    #: Samples between re-anchorings of the running sum.
    REANCHOR_INTERVAL = 256

    def __init__(self, history: HermiteHistory, window: float) -> None:
        self.history = history
        self.window = float(window)
        self._first = 0          # first interval index in the running sum
        self._sum = 0.0          # Neumaier sum of interval integrals [first, n - 2]
        self._compensation = 0.0
        self._counted = 0        # interval integrals added so far
        self._since_anchor = 0

    def _add(self, x: float) -> None:
        total = self._sum + x
        if abs(self._sum) >= abs(x):
            self._compensation += (self._sum - total) + x
        else:
            self._compensation += (x - total) + self._sum
        self._sum = total

    def _reanchor(self) -> None:
        self._sum = math.fsum(self.history._interval_integrals[self._first:])
        self._compensation = 0.0
        self._since_anchor = 0

    def start_interval(self) -> int:
        """Index k of the interval holding the window's start (-1: before the first sample).

        Brings the running sum up to date with the history's samples (call after each
        ``history.append``)."""
        history = self.history
        integrals = history._interval_integrals
        while self._counted < len(integrals):
            self._add(integrals[self._counted])
            self._counted += 1
            self._since_anchor += 1
        times = history._times
        start = times[-1] - self.window
        if start < times[0]:
            return -1
        # Interval k = first - 1 must satisfy t_k <= start < t_{k+1} (or k = n - 2).
        last_interval = len(times) - 2
        while self._first <= last_interval and times[self._first] <= start:
            self._add(-integrals[self._first])
            self._first += 1
        if self._since_anchor >= self.REANCHOR_INTERVAL:
            self._reanchor()
        return self._first - 1

    def integral(self) -> tuple[float, int]:
        """(``int_{t-W}^{t} f ds``, the start interval index), t the last sample time."""
        history = self.history
        k = self.start_interval()
        running = self._sum + self._compensation
        if k < 0:
            return history._values[0] * (history._times[0] - (history._times[-1] - self.window)) \
                + running, k
        start = history._times[-1] - self.window
        return (history._interval_integrals[k] - history._partial_integral(k, start)) \
            + running, k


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
