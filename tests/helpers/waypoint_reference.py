"""An independent reference for waypoint following, written from docs/scenarios.md's
definition (not from the C core or harness/control/waypoints.py):

* the period means ``theta_bar, x_bar, y_bar`` are ``(1/T) int_{t-T}^{t}`` of the cubic Hermite
  interpolant of the samples (value and slope; the slopes of x and y are (4)-(5):
  ``x' = u cos theta - omega b sin theta``, ``y' = u sin theta + omega b cos theta``), the
  first sample held before it; each interval integrated here by 3-point Gauss-Legendre
  quadrature (exact for a cubic), the whole window summed with math.fsum at every point;
* ``omega_bar = (theta(t) - theta(t - T)) / T``;
* at each communication point the waypoints within ``acceptance_radius`` of
  ``(x_bar, y_bar)`` are reached in turn; ``theta_r`` is the next one's bearing
  ``atan2(y_w - y_bar, x_w - x_bar)`` moved by the multiple of 2 pi nearest to theta_bar;
  ``T_I = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-torque_limit)``; after the last
  waypoint ``T_I = 0`` and theta_r keeps its last value.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

_NODES = (0.5 - 0.5 * math.sqrt(0.6), 0.5, 0.5 + 0.5 * math.sqrt(0.6))
_WEIGHTS = (5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0)


class HermiteSamples:
    """Samples (t, value, slope) and the exact integral and value of their Hermite cubic."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.v: list[float] = []
        self.s: list[float] = []
        self._whole: dict[int, float] = {}   # the integrals of whole intervals, once each

    def append(self, t: float, v: float, s: float) -> None:
        self.t.append(t)
        self.v.append(v)
        self.s.append(s)

    def _cubic(self, k: int, time: float) -> float:
        t0, t1 = self.t[k], self.t[k + 1]
        h = t1 - t0
        x = (time - t0) / h
        h00, h10 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x
        h01, h11 = -2 * x**3 + 3 * x**2, x**3 - x**2
        return h00 * self.v[k] + h10 * h * self.s[k] + h01 * self.v[k + 1] + h11 * h * self.s[k + 1]

    def value(self, time: float) -> float:
        if time <= self.t[0]:
            return self.v[0]
        k = min(bisect.bisect_right(self.t, time) - 1, len(self.t) - 2)
        return self._cubic(k, time) if k >= 0 and len(self.t) > 1 else self.v[-1]

    def integral(self, a: float, b: float) -> float:
        """int_a^b of the interpolant (the first value held before the first sample)."""
        pieces = []
        if a < self.t[0]:
            pieces.append(self.v[0] * (min(b, self.t[0]) - a))
        first = max(bisect.bisect_right(self.t, a) - 1, 0)
        for k in range(first, min(bisect.bisect_left(self.t, b) + 1, len(self.t) - 1)):
            lo, hi = max(a, self.t[k]), min(b, self.t[k + 1])
            if hi > lo:
                whole = lo == self.t[k] and hi == self.t[k + 1]
                if whole and k in self._whole:
                    pieces.append(self._whole[k])
                    continue
                piece = (hi - lo) * math.fsum(w * self._cubic(k, lo + n * (hi - lo))
                                              for n, w in zip(_NODES, _WEIGHTS))
                if whole:
                    self._whole[k] = piece
                pieces.append(piece)
        return math.fsum(pieces)


@dataclass
class WaypointPoint:
    theta_mean: float
    x_mean: float
    y_mean: float
    theta_reference: float
    heading_torque: float
    reached: int


class WaypointReference:
    """The waypoint PD law of docs/scenarios.md, one communication point at a time."""

    def __init__(self, waypoints, acceptance_radius, kp, kd, period, wheel_offset,
                 torque_limit=math.inf) -> None:
        self.waypoints = [tuple(map(float, p)) for p in waypoints]
        self.radius, self.kp, self.kd = acceptance_radius, kp, kd
        self.period, self.b, self.limit = period, wheel_offset, torque_limit
        self.theta, self.x, self.y = HermiteSamples(), HermiteSamples(), HermiteSamples()
        self.reached = 0
        self.last_reference = None

    def point(self, t, theta, omega, x, y, u) -> WaypointPoint:
        b = self.b
        self.theta.append(t, theta, omega)
        self.x.append(t, x, u * math.cos(theta) - omega * b * math.sin(theta))
        self.y.append(t, y, u * math.sin(theta) + omega * b * math.cos(theta))
        T, start = self.period, t - self.period
        theta_bar = self.theta.integral(start, t) / T
        x_bar, y_bar = self.x.integral(start, t) / T, self.y.integral(start, t) / T
        omega_bar = (theta - self.theta.value(start)) / T
        while (self.reached < len(self.waypoints)
               and math.dist((x_bar, y_bar), self.waypoints[self.reached]) < self.radius):
            self.reached += 1
        if self.reached == len(self.waypoints):
            reference = self.last_reference if self.last_reference is not None else theta_bar
            torque = 0.0
        else:
            xw, yw = self.waypoints[self.reached]
            angle = math.atan2(yw - y_bar, xw - x_bar)
            turns = (theta_bar - angle) / (2.0 * math.pi)
            reference = angle + 2.0 * math.pi * round(turns)
            self.last_reference = reference
            torque = -self.kp * (theta_bar - reference) - self.kd * omega_bar
            torque = max(-self.limit, min(self.limit, torque))
        return WaypointPoint(theta_bar, x_bar, y_bar, reference, torque, self.reached)
