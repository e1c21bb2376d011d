"""Metrics of closed-loop runs: settling time and the net speed (12) over the last period."""
from __future__ import annotations

import math

import numpy as np
from dataclasses import dataclass
from typing import Sequence

from numpy.typing import NDArray

from ..errors import ScenarioError

__all__ = ["settling_time", "net_speed_last_period", "hermite_value", "cross_track_stats",
           "obstacle_clearance", "GoalApproach", "goal_approach"]


def settling_time(time: NDArray[np.float64], signal: NDArray[np.float64], start: float,
                  target: float, band: float) -> float:
    """Time after ``start`` [s] from which |signal - target| <= band for good.

    The crossing into the band is located by linear interpolation between the last
    sample outside it and the next one.  0 if the signal is inside the band from
    ``start`` on; NaN if it is still outside at the last sample.
    """
    after = time >= start
    t, error = time[after], np.abs(signal[after] - target)
    outside = np.flatnonzero(error > band)
    if outside.size == 0:
        return 0.0
    i = int(outside[-1])
    if i == t.size - 1:
        return math.nan
    fraction = (error[i] - band) / (error[i] - error[i + 1])
    return float(t[i] + fraction * (t[i + 1] - t[i]) - start)


def hermite_value(time: NDArray[np.float64], values: NDArray[np.float64],
                  slopes: NDArray[np.float64], at: float) -> float:
    """The cubic Hermite interpolant of (``time``, ``values``, ``slopes``) at ``at``
    (``time[0] <= at <= time[-1]``): exact for cubics, O(h^4) otherwise.  Written out here
    so that the turn needs no scipy (whose import costs 0.3 s)."""
    k = int(np.searchsorted(time, at, side="right")) - 1
    k = min(max(k, 0), time.size - 2)
    t0, t1 = float(time[k]), float(time[k + 1])
    h = t1 - t0
    s = (at - t0) / h
    s2, s3 = s * s, s * s * s
    return ((2.0 * s3 - 3.0 * s2 + 1.0) * float(values[k]) + (s3 - 2.0 * s2 + s) * h * float(slopes[k])
            + (-2.0 * s3 + 3.0 * s2) * float(values[k + 1]) + (s3 - s2) * h * float(slopes[k + 1]))


def net_speed_last_period(time: NDArray[np.float64], x: NDArray[np.float64],
                          y: NDArray[np.float64], x_rate: NDArray[np.float64],
                          y_rate: NDArray[np.float64], period: float) -> float:
    """Net speed (12) [m/s] over [t_end - T, t_end], x and y Hermite-interpolated at t_end - T."""
    start = time[-1] - period
    if start < time[0]:
        raise ScenarioError(f"the run ({time[-1] - time[0]:g} s) is shorter than one period")
    x0 = hermite_value(time, x, x_rate, start)
    y0 = hermite_value(time, y, y_rate, start)
    return math.hypot(x[-1] - x0, y[-1] - y0) / period


def cross_track_stats(time: NDArray[np.float64], cross_track: NDArray[np.float64],
                      start: float) -> tuple[float, float]:
    """(RMS, max |.|) of the cross-track error [m] over ``time >= start`` [s]: the RMS
    time-weighted by the trapezoid rule (the grid need not be uniform).  NaN, NaN when fewer
    than two samples lie there."""
    after = time >= start
    t, e = time[after], np.asarray(cross_track, dtype=float)[after]
    if t.size < 2:
        return math.nan, math.nan
    square = e * e
    mean_square = float(np.sum(np.diff(t) * 0.5 * (square[1:] + square[:-1])) / (t[-1] - t[0]))
    return math.sqrt(mean_square), float(np.max(np.abs(e)))


def obstacle_clearance(x: Sequence[float], y: Sequence[float],
                       obstacles: Sequence[Sequence[float]]) -> float:
    """``min`` over the points ``(x, y)`` and the discs ``(cx, cy, r)`` of ``|p - c| - r``
    [m]: the distance of the points from every disc's edge (< 0 inside one; inf without
    obstacles)."""
    if not len(obstacles):
        return math.inf
    px, py = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return min(float(np.min(np.hypot(px - cx, py - cy))) - float(r) for cx, cy, r in obstacles)


@dataclass(frozen=True)
class GoalApproach:
    """How the period-mean path met a goal pose: ``arrival_time`` [s] (None if never within
    the acceptance radius), ``goal_error`` [m] (the closest approach), ``goal_heading_error``
    [rad] (theta_bar minus the goal heading, wrapped to [-pi, pi), at the closest approach)."""

    arrival_time: float | None
    goal_error: float
    goal_heading_error: float


def goal_approach(time: NDArray[np.float64], x_mean: NDArray[np.float64],
                  y_mean: NDArray[np.float64], theta_mean: NDArray[np.float64],
                  goal: Sequence[float], acceptance_radius: float, start: float) -> GoalApproach:
    """The :class:`GoalApproach` of the period means over ``time >= start`` [s] (the first
    period, before the means are defined, is left out) to ``goal = (x, y, heading)``."""
    after = np.asarray(time) >= start
    if not np.any(after):
        return GoalApproach(None, math.nan, math.nan)
    t = np.asarray(time)[after]
    distance = np.hypot(np.asarray(x_mean)[after] - goal[0], np.asarray(y_mean)[after] - goal[1])
    inside = np.nonzero(distance <= acceptance_radius)[0]
    closest = int(np.argmin(distance))
    error = float(np.asarray(theta_mean)[after][closest]) - float(goal[2])
    wrapped = (error + math.pi) % (2.0 * math.pi) - math.pi
    return GoalApproach(float(t[inside[0]]) if inside.size else None, float(distance[closest]),
                        float(wrapped))
