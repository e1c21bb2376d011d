"""Reference schedules and trailing period means shared by the heading laws beyond the paper.

SI units: time [s], angles [rad], positions [m].  ``T = 2 pi / Omega`` is the forcing period.

Definitions (issue 10), with the sleigh at rest at heading 0 and at the origin before t = 0:

    theta_bar(t) = (1/T) int_{t-T}^{t} theta ds,    omega_bar(t) = (theta(t) - theta(t-T)) / T
    x_bar, y_bar likewise (period means of the centre of mass, (4)-(5) giving their slopes).

The window integrals are exact integrals of the cubic Hermite interpolant of the samples
(:class:`~harness.control.integral.HermiteHistory`) kept as O(1) running sums
(:class:`~harness.control.integral.TrailingWindow`), the same rule as the paper's integral
law (25), so ``theta_bar`` here is bit-for-bit the window of
:class:`~harness.control.integral.IntegralHeadingController`.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Mapping, Sequence

from .. import defaults
from ..errors import ControllerError
from .integral import HermiteHistory, TrailingWindow

__all__ = ["ReferenceSchedule", "PeriodMeans", "MeanState"]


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
            new = running + piece
            if abs(running) >= abs(piece):
                compensation += (running - new) + piece
            else:
                compensation += (piece - new) + running
            running = new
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
        u, w, th = outputs["u"], outputs["omega"], outputs["theta"]
        b = self.wheel_offset
        self.theta.append(time, th, w)
        self.x.append(time, outputs["x"], u * math.cos(th) - w * b * math.sin(th))   # (4)
        self.y.append(time, outputs["y"], u * math.sin(th) + w * b * math.cos(th))   # (5)
        T = self.window
        start = time - T
        (theta_integral, _), (x_integral, _), (y_integral, _) = (
            window.integral() for window in self._windows)
        return MeanState(
            theta=theta_integral / T,
            omega=(self.theta.value(time) - self.theta.value(start)) / T,
            omega_rate=(self.theta.slope(time) - self.theta.slope(start)) / T,
            x=x_integral / T, y=y_integral / T,
            x_rate=(self.x.value(time) - self.x.value(start)) / T,
            y_rate=(self.y.value(time) - self.y.value(start)) / T)

    def at(self, time: float) -> MeanState:
        """The means at any ``time`` up to the last sample (recomputed from the samples; the
        running :class:`~harness.control.integral.TrailingWindow` sums serve :meth:`update`)."""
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
