"""Metrics of closed-loop runs: settling time and the net speed (12) over the last period,
the motor's work, and :func:`run_metrics`, the one function that turns any run's signals
(a :class:`~harness.simulation.loop.ClosedLoopRun` of a scenario or of the turn, a
:class:`~harness.system.masters.SystemRun` of any master) into the metric keys of
``sleigh run --json``."""
from __future__ import annotations

import math

import numpy as np
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from numpy.typing import NDArray

from .. import defaults
from ..errors import ScenarioError

__all__ = ["settling_time", "net_speed_last_period", "hermite_value", "cross_track_stats",
           "obstacle_clearance", "GoalApproach", "goal_approach", "step_response",
           "motor_work", "run_metrics", "RUN_METRIC_KEYS"]

#: The metric keys of ``sleigh run --json`` that :func:`run_metrics` computes, in order.
RUN_METRIC_KEYS = ("name", "amplitude", "heading_final", "settling_time", "overshoot",
                   "vnet_final", "peak_heading_torque", "waypoint_times", "energy")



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


def step_response(time: NDArray[np.float64], theta_mean: NDArray[np.float64], start: float,
                  before: float, after: float) -> tuple[float | None, float]:
    """(settling time [s] or None if not settled, overshoot >= 0) of the period-mean heading
    after the reference step ``before -> after`` [rad] at ``start`` [s]: the settling time
    from ``start`` until |theta_bar - after| stays within 2 % of |after - before|
    (:func:`settling_time`), the overshoot max over t >= start of
    (theta_bar - after) sign(step) / |step|, at least 0."""
    size = abs(after - before)
    settle = settling_time(time, theta_mean, start, after, defaults.SETTLING_FRACTION * size)
    direction = 1.0 if after > before else -1.0
    excess = (np.asarray(theta_mean)[np.asarray(time) >= start] - after) * direction / size
    return (None if math.isnan(settle) else settle), max(0.0, float(np.max(excess)))


_GAUSS_NODES = (0.5 - math.sqrt(15.0) / 10.0, 0.5, 0.5 + math.sqrt(15.0) / 10.0)
_GAUSS_WEIGHTS = (5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0)


def motor_work(time: NDArray[np.float64], signals: Mapping[str, NDArray[np.float64]],
               rotor_inertia: float, input_derivatives: bool) -> float:
    """The rotor motor's work [J], int tau_m phi_dot dt with ``-I_r phi'' = tau``
    (see :mod:`harness.scenarios.run`):
    ``W = I_r [omega phi_dot] + (I_r/2) [phi_dot^2] + int tau omega dt``, the last summed
    step by step with the torque the plant was given over each step (with
    ``input_derivatives`` the Taylor polynomial of ``torque``, ``torque_rate``,
    ``torque_accel``; else the held value) times ``omega`` of the cubic Hermite
    interpolant of ``theta`` (3-point Gauss, exact for that polynomial)."""
    ir = rotor_inertia
    w, phi_dot, th = signals["omega"], signals["phi_dot"], signals["theta"]
    h = np.diff(time)
    value = np.asarray(signals["torque"])[:-1]
    if input_derivatives:
        rate = np.asarray(signals["torque_rate"])[:-1]
        accel = np.asarray(signals["torque_accel"])[:-1]
    else:
        rate, accel = np.zeros_like(value), np.zeros_like(value)
    th0, th1, w0, w1 = th[:-1], th[1:], w[:-1], w[1:]
    total = np.zeros_like(h)
    for node, weight in zip(_GAUSS_NODES, _GAUSS_WEIGHTS):
        # d/ds of the cubic Hermite through (th0, w0), (th1, w1) at s = node h
        slope = ((th0 - th1) * (6.0 * node**2 - 6.0 * node) / h
                 + w0 * (3.0 * node**2 - 4.0 * node + 1.0) + w1 * (3.0 * node**2 - 2.0 * node))
        s = node * h
        total += weight * (value + rate * s + 0.5 * accel * s * s) * slope
    supplied = math.fsum((total * h).tolist())
    return (ir * (w[-1] * phi_dot[-1] - w[0] * phi_dot[0])
            + 0.5 * ir * (phi_dot[-1] ** 2 - phi_dot[0] ** 2) + supplied)


def run_metrics(time: NDArray[np.float64], signals: Mapping[str, NDArray[np.float64]], *,
                name: str, amplitude: float | None, period: float, wheel_offset: float,
                rotor_inertia: float, last_step: tuple[float, float, float] | None,
                waypoint_times: Sequence[float] | None, input_derivatives: bool
                ) -> dict[str, Any]:
    """The metric keys of ``sleigh run --json`` (:data:`RUN_METRIC_KEYS`) of one run, from
    its signals over ``time`` [s], whoever ran it.

    ``signals``: the plant's ``u, omega, theta, x, y, phi_dot``, the period-mean heading
    ``theta_mean``, the heading law's torque ``heading_torque`` and the torque the plant was
    given, ``torque`` (and ``torque_rate``, ``torque_accel`` with ``input_derivatives``).
    ``period``: T = 2 pi / Omega [s]; ``wheel_offset`` b [m] (for (4)-(5)); ``rotor_inertia``
    I_r [kg m^2]; ``last_step``: (time [s], theta_r before, after [rad]) of the reference's
    last step, or None (no step: settling_time and overshoot None); ``waypoint_times``: the
    times the waypoints were reached [s], or None without waypoints.

    Keys: ``heading_final`` theta_bar at the end [rad]; ``settling_time``, ``overshoot``
    (:func:`step_response`); ``vnet_final`` the net speed (12) over the last period [m/s];
    ``peak_heading_torque`` max |T_I| [N m]; ``energy`` the motor's work (:func:`motor_work`)
    [J], None when ``phi_dot`` is not among the signals."""
    b = wheel_offset
    u, w, th = signals["u"], signals["omega"], signals["theta"]
    x_rate = u * np.cos(th) - w * b * np.sin(th)   # (4)
    y_rate = u * np.sin(th) + w * b * np.cos(th)   # (5)
    settle, overshoot = (step_response(time, signals["theta_mean"], *last_step)
                         if last_step is not None else (None, None))
    return {
        "name": name,
        "amplitude": amplitude,
        "heading_final": float(signals["theta_mean"][-1]),
        "settling_time": settle,
        "overshoot": overshoot,
        "vnet_final": net_speed_last_period(time, signals["x"], signals["y"], x_rate, y_rate,
                                            period),
        "peak_heading_torque": float(np.max(np.abs(signals["heading_torque"]))),
        "waypoint_times": (None if waypoint_times is None
                           else [float(t) for t in waypoint_times]),
        "energy": (motor_work(time, signals, rotor_inertia, input_derivatives)
                   if "phi_dot" in signals else None),
    }
