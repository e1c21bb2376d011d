"""Reference schedules and trailing period means shared by the heading laws beyond the paper.

SI units: time [s], angles [rad], positions [m].  ``T = 2 pi / Omega`` is the forcing period.

Definitions (issue 10), with the sleigh at rest at heading 0 and at the origin before t = 0:

    theta_bar(t) = (1/T) int_{t-T}^{t} theta ds,    omega_bar(t) = (theta(t) - theta(t-T)) / T
    x_bar, y_bar likewise (period means of the centre of mass, (4)-(5) giving their slopes).

The window integrals are exact integrals of the cubic Hermite interpolant of the samples
(:class:`HermiteHistory`) kept as O(1) running sums (:class:`TrailingWindow`), the same rule
as the controller FMU's C core (the paper's integral law (25)).  They serve the laws that run
in Python (the ``[path]`` follower, the gym environment); every built-in law runs in C.

Why this module is long: the histories, their running windows, the step schedules and the
period means are one computation (the means read the windows' and the histories' state), and
:meth:`PeriodMeans.update_values`, the path follower's step, writes out the appends and
the Hermite formulas for the three histories at once (their windows advance together,
:meth:`TrailingWindow.advance`).
"""
from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from .. import defaults
from ..errors import ControllerError

__all__ = ["ReferenceSchedule", "PeriodMeans", "MeanState", "HermiteHistory", "TrailingWindow"]



def neumaier_add(total: float, compensation: float, values: Iterable[float]) -> tuple[float, float]:
    """``(total, compensation)`` after adding each of ``values`` in order by Neumaier's
    compensated summation (the sum is ``total + compensation``): the one summation step of
    the running windows and the schedules."""
    for x in values:
        new = total + x
        if abs(total) >= abs(x):
            compensation += (total - new) + x
        else:
            compensation += (x - new) + total
        total = new
    return total, compensation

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
        self._sum, self._compensation = neumaier_add(self._sum, self._compensation, (x,))

    def _reanchor(self) -> None:
        self._sum = math.fsum(self.history._interval_integrals[self._first:])
        self._compensation = 0.0
        self._since_anchor = 0

    def start_interval(self) -> int:
        """Index k of the interval holding the window's start (-1: before the first sample).

        Brings the running sum up to date with the history's samples (call after each
        ``history.append``)."""
        return TrailingWindow.advance((self,))

    @staticmethod
    def advance(windows: Sequence["TrailingWindow"]) -> int:
        """:meth:`start_interval` of several windows of one length over histories of the same
        sample times (the period means' theta, x and y): the window's start is found once,
        and each running sum takes its intervals in the same order as alone (the Neumaier
        steps of :meth:`_add` written out: the path follower advances three windows at every
        step)."""
        lead = windows[0]
        times = lead.history._times
        count = len(times) - 1          # interval integrals stored
        counted, first = lead._counted, lead._first
        start = times[-1] - lead.window
        before = start < times[0]
        passed = first
        if not before:
            # Interval k = first - 1 must satisfy t_k <= start < t_{k+1} (or k = n - 2).
            while passed < count and times[passed] <= start:
                passed += 1
        for window in windows:
            integrals = window.history._interval_integrals
            # window._add(x) for the new intervals, then window._add(-x) for those passed
            window._sum, window._compensation = neumaier_add(
                window._sum, window._compensation,
                itertools.chain(integrals[counted:count], [-x for x in integrals[first:passed]]))
            window._counted, window._first = count, passed
            window._since_anchor += count - counted
            if not before and window._since_anchor >= window.REANCHOR_INTERVAL:
                window._reanchor()
        return -1 if before else passed - 1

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


class ReferenceSchedule:
    """A heading reference of steps: ``theta_r(t) = theta_i`` for ``t_i <= t < t_{i+1}``
    (and ``theta_0`` before ``t_0``); ``points`` are ``(t_i [s], theta_i [rad])`` with
    strictly increasing times, at most ``MAX_SCHEDULE_POINTS``.  Duck-compatible with
    :class:`~harness.control.integral.HeadingReference` (``value``, ``integral``).

    Both lookups are binary searches, O(log m) for m points, whatever the run's length."""

    def __init__(self, points: Sequence[Sequence[float]]) -> None:
        if not points:
            raise ControllerError("a reference schedule needs at least one (time, heading) point")
        if len(points) > defaults.MAX_SCHEDULE_POINTS:
            raise ControllerError(f"a reference schedule of {len(points)} points is longer than "
                                  f"the cap {defaults.MAX_SCHEDULE_POINTS}")
        times = [float(p[0]) for p in points]
        values = [float(p[1]) for p in points]
        for a, b in zip(times, times[1:]):
            if not b > a:
                raise ControllerError(f"reference times must increase: {b!r} after {a!r}")
        self.times = tuple(times)
        self.values = tuple(values)
        # cumulative[j] = int_{t_0}^{t_j} theta_r dt, summed with compensation (Neumaier)
        cumulative, running, compensation = [0.0], 0.0, 0.0
        for j in range(1, len(times)):
            piece = values[j - 1] * (times[j] - times[j - 1])
            running, compensation = neumaier_add(running, compensation, (piece,))
            cumulative.append(running + compensation)
        self._cumulative = tuple(cumulative)

    def value(self, time: float) -> float:
        """theta_r(time) [rad] (right-continuous at each step)."""
        index = bisect.bisect_right(self.times, time) - 1
        return self.values[max(index, 0)]

    def integral(self, start: float, end: float) -> float:
        """int_start^end theta_r dt [rad s], O(log m).

        ``theta_0 L + (theta_a - theta_0) L`` (``L = end - start``, ``a`` the entry in force
        at ``start``), plus the steps inside ``(start, end)``: one step exactly as
        ``(theta_b - theta_a)(end - t_b)``, more from the compensated cumulative integrals
        (rounding ~ eps |int_{t_0}^{end} theta_r|).  For two points this is the arithmetic
        of HeadingReference.integral, bit for bit."""
        times, values = self.times, self.values
        length = end - start
        a = max(bisect.bisect_right(times, start) - 1, 0)
        b = max(bisect.bisect_left(times, end) - 1, a)
        total = values[0] * length
        if a >= 1:
            total += (values[a] - values[0]) * length
        if b == a + 1:
            total += (values[b] - values[a]) * (end - times[b])
        elif b > a + 1:
            cumulative = self._cumulative
            total += ((cumulative[b] - cumulative[a + 1]) - values[a] * (times[b] - times[a + 1])
                      + (values[b] - values[a]) * (end - times[b]))
        return total

    @property
    def switch_times(self) -> tuple[float, ...]:
        """The step times after the first point [s]."""
        return self.times[1:]

    def last_step(self) -> tuple[float, float, float] | None:
        """``(time, before, after)`` of the last step whose heading changes, or None."""
        for i in range(len(self.times) - 1, 0, -1):
            if self.values[i] != self.values[i - 1]:
                return self.times[i], self.values[i - 1], self.values[i]
        return None


@dataclass(frozen=True)
class MeanState:
    """The trailing period means at one instant.

    Attributes: theta [rad], omega [rad/s] (= d theta_bar/dt), omega_rate [rad/s^2]
    (= d omega_bar/dt), x, y [m], x_rate, y_rate [m/s] (= d x_bar/dt, d y_bar/dt).
    """

    theta: float
    omega: float
    omega_rate: float
    x: float
    y: float
    x_rate: float
    y_rate: float


class PeriodMeans:
    """Trailing period means of ``theta, x, y`` fed one sample per communication point."""

    def __init__(self, window: float, wheel_offset: float) -> None:
        """window: ``T`` [s]; wheel_offset: ``b`` [m], for the slopes (4)-(5) of x and y."""
        if not (math.isfinite(window) and window > 0.0):
            raise ControllerError(f"window must be a finite number > 0 s, got {window!r}")
        self.window = float(window)
        self.wheel_offset = float(wheel_offset)
        self.reset()

    def reset(self) -> None:
        self.theta = HermiteHistory()
        self.x = HermiteHistory()
        self.y = HermiteHistory()
        self._windows = tuple(TrailingWindow(history, self.window)
                              for history in (self.theta, self.x, self.y))

    def update(self, time: float, outputs: Mapping[str, float]) -> MeanState:
        """Store the sample at ``time`` [s] and return the means at ``time``."""
        return MeanState(*self.update_values(time, outputs))

    def update_values(self, time: float, outputs: Mapping[str, float]) -> tuple[float, ...]:
        """:meth:`update` as the tuple ``(theta, omega, omega_rate, x, y, x_rate, y_rate)``
        of the :class:`MeanState` fields (the path follower's step needs no MeanState).

        The three histories share their sample times, so their appends, the window's start
        and the Hermite basis at the start are computed once; every value is the arithmetic
        of :meth:`HermiteHistory.append`, :meth:`TrailingWindow.advance`,
        :meth:`HermiteHistory._partial_integral`, ``_value_on`` and ``_slope_on``, in their
        order (so the same bits)."""
        u, w, th = outputs["u"], outputs["omega"], outputs["theta"]
        b = self.wheel_offset
        theta, x, y = self.theta, self.x, self.y
        x_value, y_value = outputs["x"], outputs["y"]
        sin_th, cos_th = math.sin(th), math.cos(th)
        x_slope = u * cos_th - w * b * sin_th   # (4)
        y_slope = u * sin_th + w * b * cos_th   # (5)
        times = theta._times
        if times:   # HermiteHistory.append of the three
            last = times[-1]
            if not time > last:
                raise ControllerError(f"sample times must increase: {time!r} after {last!r}")
            h = time - last
            theta._interval_integrals.append(
                h * (0.5 * (theta._values[-1] + th) + h * (theta._slopes[-1] - w) / 12.0))
            x._interval_integrals.append(
                h * (0.5 * (x._values[-1] + x_value) + h * (x._slopes[-1] - x_slope) / 12.0))
            y._interval_integrals.append(
                h * (0.5 * (y._values[-1] + y_value) + h * (y._slopes[-1] - y_slope) / 12.0))
        time = float(time)
        times.append(time)
        theta._values.append(float(th))
        theta._slopes.append(float(w))
        x._times.append(time)
        x._values.append(float(x_value))
        x._slopes.append(float(x_slope))
        y._times.append(time)
        y._values.append(float(y_value))
        y._slopes.append(float(y_slope))
        T = self.window
        windows = self._windows
        k = TrailingWindow.advance(windows)  # the interval holding the window's start, or -1
        start = times[-1] - T
        integral = []
        if k < 0:   # TrailingWindow.integral() of each, before the first sample
            for window in windows:
                integral.append(window.history._values[0] * (times[0] - start)
                                + (window._sum + window._compensation))
            theta_then, omega_then, x_then, y_then = theta._values[0], 0.0, x._values[0], y._values[0]
        else:
            # on interval k (the three share the times): the partial integral, the value
            # and the slope at the window's start
            t0 = times[k]
            h = times[k + 1] - t0
            s = (start - t0) / h
            s2, s3, s4 = s * s, s * s * s, s * s * s * s
            p0, p1 = 0.5 * s4 - s3 + s, 0.25 * s4 - 2.0 * s3 / 3.0 + 0.5 * s2
            p2, p3 = s3 - 0.5 * s4, 0.25 * s4 - s3 / 3.0
            for window in windows:
                history = window.history
                values, slopes = history._values, history._slopes
                partial = h * (values[k] * p0 + h * slopes[k] * p1
                               + values[k + 1] * p2 + h * slopes[k + 1] * p3)
                integral.append((history._interval_integrals[k] - partial)
                                + (window._sum + window._compensation))
            v0, v1 = 2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s
            v2, v3 = 3.0 * s2 - 2.0 * s3, s3 - s2
            values, slopes = theta._values, theta._slopes
            theta_then = (values[k] * v0 + h * slopes[k] * v1
                          + values[k + 1] * v2 + h * slopes[k + 1] * v3)
            omega_then = ((values[k] - values[k + 1]) * (6.0 * s2 - 6.0 * s) / h
                          + slopes[k] * (3.0 * s2 - 4.0 * s + 1.0)
                          + slopes[k + 1] * (3.0 * s2 - 2.0 * s))
            values, slopes = x._values, x._slopes
            x_then = (values[k] * v0 + h * slopes[k] * v1
                      + values[k + 1] * v2 + h * slopes[k + 1] * v3)
            values, slopes = y._values, y._slopes
            y_then = (values[k] * v0 + h * slopes[k] * v1
                      + values[k + 1] * v2 + h * slopes[k + 1] * v3)
        return (integral[0] / T, (th - theta_then) / T, (w - omega_then) / T,
                integral[1] / T, integral[2] / T,
                (x._values[-1] - x_then) / T, (y._values[-1] - y_then) / T)

    def at(self, time: float) -> MeanState:
        """The means at any ``time`` up to the last sample (recomputed from the samples; the
        running :class:`TrailingWindow` sums serve :meth:`update`)."""
        T = self.window
        start = time - T
        theta_then = self.theta.value(start)
        omega_then = self.theta.slope(start)
        return MeanState(
            theta=self.theta.integral(start, time) / T,
            omega=(self.theta.value(time) - theta_then) / T,
            omega_rate=(self.theta.slope(time) - omega_then) / T,
            x=self.x.integral(start, time) / T,
            y=self.y.integral(start, time) / T,
            x_rate=(self.x.value(time) - self.x.value(start)) / T,
            y_rate=(self.y.value(time) - self.y.value(start)) / T)
