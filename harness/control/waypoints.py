"""Waypoint following: the PD law of :mod:`harness.control.pd` aimed at the next waypoint.

SI units: positions [m], angles [rad], torques [N m].  With the trailing period means
``x_bar, y_bar, theta_bar`` (:mod:`harness.control.schedule`) and the current waypoint
``(x_w, y_w)``:

    theta_r = atan2(y_w - y_bar, x_w - x_bar), unwrapped to the branch nearest theta_bar;
    T_I     = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-torque_limit).

A waypoint is reached when ``|(x_bar, y_bar) - waypoint| < acceptance_radius`` at a
communication point; the next one becomes the target at once.  After the last, T_I = 0
(and the recorded theta_r keeps its last value).
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

from ..errors import ControllerError
from .base import TorqueCommand
from .pd import PDHeadingController
from .schedule import ReferenceSchedule

__all__ = ["WaypointController", "bearing"]


def bearing(target: tuple[float, float], x: float, y: float, near: float) -> float:
    """atan2(y_w - y, x_w - x) [rad] shifted by a multiple of 2 pi to lie within pi of ``near``."""
    angle = math.atan2(target[1] - y, target[0] - x)
    return angle + 2.0 * math.pi * round((near - angle) / (2.0 * math.pi))


class WaypointController:
    """Heading control through a list of waypoints (a Controller); ``reached_times`` [s]."""

    def __init__(self, kp: float, kd: float, window: float, waypoints: Sequence[Sequence[float]],
                 acceptance_radius: float, wheel_offset: float,
                 torque_limit: float = math.inf) -> None:
        if not waypoints:
            raise ControllerError("waypoints must not be empty")
        if not (math.isfinite(acceptance_radius) and acceptance_radius > 0.0):
            raise ControllerError(f"acceptance_radius must be a finite number > 0 m, "
                                  f"got {acceptance_radius!r}")
        self.waypoints = tuple((float(p[0]), float(p[1])) for p in waypoints)
        self.acceptance_radius = float(acceptance_radius)
        self.pd = PDHeadingController(kp, kd, window, ReferenceSchedule([(0.0, 0.0)]),
                                      wheel_offset, torque_limit)
        self.reset()

    def reset(self) -> None:
        self.pd.reset()
        self.index = 0
        self.reached_times: list[float] = []
        self._last: dict[str, float] = {}

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        mean = self.pd.means.update(t, outputs)
        while (self.index < len(self.waypoints)
               and math.hypot(mean.x - self.waypoints[self.index][0],
                              mean.y - self.waypoints[self.index][1]) < self.acceptance_radius):
            self.reached_times.append(float(t))
            self.index += 1
        if self.index >= len(self.waypoints):
            command, theta_r = TorqueCommand(0.0), self._last.get("theta_reference", mean.theta)
        else:
            target = self.waypoints[self.index]
            theta_r = bearing(target, mean.x, mean.y, mean.theta)
            dx, dy = target[0] - mean.x, target[1] - mean.y
            # d/dt atan2(dy, dx) with d(dx)/dt = -x_bar', d(dy)/dt = -y_bar'
            theta_r_rate = (dx * -mean.y_rate - dy * -mean.x_rate) / (dx * dx + dy * dy)
            command = self.pd.law(mean, theta_r, theta_r_rate)
        self._last = {"theta_mean": mean.theta, "theta_reference": theta_r,
                      "heading_torque": command.value, "x_mean": mean.x, "y_mean": mean.y,
                      "waypoint_index": float(self.index)}
        return command

    def observations(self) -> dict[str, float]:
        """``theta_mean``, ``theta_reference`` [rad], ``heading_torque`` [N m], ``x_mean``,
        ``y_mean`` [m] and ``waypoint_index`` (waypoints reached so far)."""
        return dict(self._last)
