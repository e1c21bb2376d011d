"""Planning from a start pose to a goal pose around disc obstacles: Dubins curves (OMPL).

SI units: positions, radii, clearances and lengths [m], headings [rad], times [s].

The sleigh's period-mean motion is the averaged unicycle model of
:mod:`harness.motion.turning`: it moves forward at the mean speed ``v_bar(A, T_b)`` on
circles of curvature ``kappa(A, T_b)``, and ``|T_b| <= torque_limit`` bounds that curvature,
so the period-mean path is a curve of bounded curvature travelled forward only: a Dubins
vehicle with the minimum turning radius :func:`minimum_turning_radius` (the period-mean
radius of the turning orbit at ``T_b = +-torque_limit``).  Planning is done in that state
space, ``(x, y, heading)`` with OMPL's ``DubinsStateSpace`` (the Open Motion Planning
Library, package ``ompl``):

* ``planner = "dubins"``: the shortest Dubins curve from start to goal (Dubins 1957: one of
  the six words LSL, RSR, LSR, RSL, RLR, LRL); infeasible if it passes within ``clearance``
  of an obstacle.
* ``planner = "rrtstar"``: RRT* (Karaman & Frazzoli 2011) over the Dubins state space, its
  edges Dubins curves (forward only: the space's distance is the asymmetric Dubins length,
  which RRT* accepts with a warning, silenced), the path-length objective, stopped after
  ``iterations`` iterations or ``time_limit`` seconds, whichever comes first, then OMPL's
  path simplification (shortcutting; ``SimpleSetup.simplifySolution``).  With a given
  ``seed`` (``ompl.util.RNG.setSeed``) and the iteration budget ending the search, the plan
  is the same on every run; a search cut by the time limit is reported
  (:attr:`PlannedPath.timed_out`).

A state is valid when it lies in the planning box (the start, goal and obstacles' bounding
box grown by :data:`BOX_MARGIN` turning radii) and at least ``r + clearance + delta/2`` from
every disc's centre, ``delta`` the spacing [m] at which OMPL checks each motion (its
arc-length resolution): any point of a checked curve is within ``delta/2`` of a checked
state, so the continuous curve keeps ``clearance`` from every disc's edge.  The returned
polyline is checked again densely (:data:`PLAN_SPACING`).

The output (:class:`PlannedPath`) is a dense polyline of the curve: points, headings and the
curvature of each piece (``+-1/R`` on the arcs, 0 on the straights), its Dubins length and
the planning time; :meth:`PlannedPath.reference_path` is the polyline the path follower
(:class:`~harness.motion.guidance.PathFollower`) follows, with that curvature for its
feedforward.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import PlanError
from ..simulation.metrics import obstacle_clearance
from .paths import PolylinePath

__all__ = ["PlannedPath", "PlannedPolyline", "plan_path", "minimum_turning_radius",
           "obstacle_clearance", "PLANNERS"]

#: The planners of a [plan] table.
PLANNERS = ("dubins", "rrtstar")
#: Spacing of the output polyline along the curve [m] (at most).
PLAN_SPACING = 0.1
#: OMPL's motion-checking resolution, as a length along the curve [m] (at most).
CHECK_SPACING = 0.2
#: The planning box: the bounding box of start, goal and obstacles grown by this many turning
#: radii (and at least BOX_MINIMUM m) on every side.
BOX_MARGIN = 4.0
BOX_MINIMUM = 10.0
#: Default RRT* iteration budget.
DEFAULT_ITERATIONS = 500
#: Time budget of OMPL's simplification of the RRT* path [s].
SIMPLIFY_TIME = 1.0
#: Most polyline points of a plan (a path of length / spacing points).
MAX_PLAN_POINTS = 200_000


@dataclass(frozen=True, eq=False)
class PlannedPath:
    """A planned path (see the module notes).

    Attributes:
        points: ``(N, 2)`` positions along the curve [m], ``PLAN_SPACING`` apart at most.
        headings: ``(N,)`` the curve's tangent angle at each point [rad] (unwrapped).
        curvatures: ``(N - 1,)`` signed curvature of each piece [1/m] (> 0 left).
        length: the Dubins length of the planned curve [m].
        planning_time: wall time of the search [s] (0 for "dubins": one closed-form curve).
        planner: "dubins" or "rrtstar".
        turning_radius: the Dubins radius planned with [m].
        states: ``(K, 3)`` the planner's states (x, y, heading) joined by Dubins curves.
        iterations: RRT* iterations run (0 for "dubins").
        timed_out: whether the time limit, not the iteration budget, ended the search.
    """

    points: NDArray[np.float64]
    headings: NDArray[np.float64]
    curvatures: NDArray[np.float64]
    length: float
    planning_time: float
    planner: str
    turning_radius: float
    states: NDArray[np.float64]
    iterations: int = 0
    timed_out: bool = False

    def reference_path(self) -> "PlannedPolyline":
        """The polyline through :attr:`points` with the planned curvature of each piece."""
        return PlannedPolyline(self.points, self.curvatures)

    def clearance(self, obstacles: Sequence[Sequence[float]]) -> float:
        """The least distance [m] of the polyline's points from the obstacles' edges."""
        return obstacle_clearance(self.points[:, 0], self.points[:, 1], obstacles)


class PlannedPolyline(PolylinePath):
    """A :class:`~harness.motion.paths.PolylinePath` whose pieces carry the planned curve's
    curvature (a dense polyline of arcs and straights: the follower's feedforward sees the
    arcs' ``+-1/R``, not the polyline's 0)."""

    kind = "planned"

    def __init__(self, points: Sequence[Sequence[float]], curvatures: Sequence[float]) -> None:
        super().__init__(points, what="planned path")
        self._curvatures = np.asarray(curvatures, dtype=float)
        if self._curvatures.shape != (self.points.shape[0] - 1,):
            raise PlanError(f"planned path: {self._curvatures.size} curvatures for "
                            f"{self.points.shape[0] - 1} pieces")
        self._max_curvature = (float(np.max(np.abs(self._curvatures)))
                               if self._curvatures.size else 0.0)
        self._curvature_list = self._curvatures.tolist()
        self.segment_starts = (0.0,)   # one segment: a plan has one speed

    def max_curvature(self) -> float:
        """The largest |curvature| of the plan's pieces [1/m] (the follower's averaged model
        covers it)."""
        return self._max_curvature

    def _inside(self, s: float) -> tuple[float, float, float, float]:
        x, y, heading, _ = super()._inside(s)
        return x, y, heading, self._curvature_list[self._piece(s)]


def minimum_turning_radius(amplitude: float, forcing_frequency: float, torque_limit: float,
                           *, plant) -> float:
    """The least turning radius [m] of the period-mean path with ``|T_b| <= torque_limit``
    at amplitude ``A``: the larger of the period-mean radii (``mean_radius``,
    :func:`~harness.motion.turning.turning_orbit`) of the orbits at ``T_b = +torque_limit``
    and ``-torque_limit`` (the radius decreases as ``|T_b|`` grows; a Dubins plan must turn
    both ways).

    Raises:
        PlanError: an infinite limit, or an orbit at the limit that does not converge.
    """
    from .turning import turning_orbit

    if not (math.isfinite(torque_limit) and torque_limit > 0.0):
        raise PlanError(f"the minimum turning radius needs a finite torque limit > 0 N m, got "
                        f"{torque_limit!r}")
    radii = []
    for bias in (torque_limit, -torque_limit):
        orbit = turning_orbit(amplitude, forcing_frequency, bias, plant=plant)
        if not orbit.converged:
            raise PlanError(f"no converged turning orbit at A = {amplitude!r} N m, T_b = "
                            f"{bias!r} N m (the torque limit)")
        radii.append(orbit.mean_radius)
    return float(max(radii))


def _pose(value: Sequence[float], name: str) -> tuple[float, float, float]:
    try:
        x, y, heading = (float(v) for v in value)
    except (TypeError, ValueError):
        raise PlanError(f"{name} must be [x, y, heading], got {value!r}"[:200]) from None
    if not all(math.isfinite(v) for v in (x, y, heading)):
        raise PlanError(f"{name} must be finite, got {[x, y, heading]!r}")
    return x, y, heading


def _discs(obstacles: Sequence[Sequence[float]]) -> list[tuple[float, float, float]]:
    discs = []
    for i, disc in enumerate(obstacles):
        try:
            cx, cy, r = (float(v) for v in disc)
        except (TypeError, ValueError):
            raise PlanError(f"obstacle {i} must be [x, y, r], got {disc!r}"[:200]) from None
        if not (math.isfinite(cx) and math.isfinite(cy) and math.isfinite(r) and r > 0.0):
            raise PlanError(f"obstacle {i} must be finite with r > 0, got {[cx, cy, r]!r}")
        discs.append((cx, cy, r))
    return discs


def _blocking_disc(pose: tuple[float, float, float], discs, clearance: float) -> int | None:
    for i, (cx, cy, r) in enumerate(discs):
        if math.hypot(pose[0] - cx, pose[1] - cy) < r + clearance:
            return i
    return None


def plan_path(start: Sequence[float], goal: Sequence[float], *, turning_radius: float,
              obstacles: Sequence[Sequence[float]] = (), clearance: float = 0.0,
              planner: str = "dubins", time_limit: float = 10.0, seed: int = 1,
              iterations: int = DEFAULT_ITERATIONS) -> PlannedPath:
    """Plan from ``start`` to ``goal`` (each ``(x, y, heading)``) with the Dubins radius
    ``turning_radius`` around the discs ``obstacles`` ``(x, y, r)`` kept ``clearance`` away
    (see the module notes).

    Raises:
        PlanError: bad input; the start or goal within ``clearance`` of an obstacle; the
            Dubins curve blocked ("dubins"); no exact solution within the time limit or the
            iteration budget ("rrtstar").  One line each.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    start_pose, goal_pose = _pose(start, "start"), _pose(goal, "goal")
    discs = _discs(obstacles)
    if not (math.isfinite(turning_radius) and turning_radius > 0.0):
        raise PlanError(f"turning_radius must be a finite number > 0 m, got {turning_radius!r}")
    if not (math.isfinite(clearance) and clearance >= 0.0):
        raise PlanError(f"clearance must be a finite number >= 0 m, got {clearance!r}")
    if planner not in PLANNERS:
        raise PlanError(f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    if not (math.isfinite(time_limit) and time_limit > 0.0):
        raise PlanError(f"time_limit must be a finite number > 0 s, got {time_limit!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 1 <= seed < 2**32:
        raise PlanError(f"seed must be an integer in [1, 2^32), got {seed!r}")
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
        raise PlanError(f"iterations must be an integer >= 1, got {iterations!r}")
    for name, pose in (("start", start_pose), ("goal", goal_pose)):
        hit = _blocking_disc(pose, discs, clearance)
        if hit is not None:
            cx, cy, r = discs[hit]
            raise PlanError(f"the {name} ({pose[0]:g}, {pose[1]:g}) is within the clearance "
                            f"{clearance:g} m of obstacle {hit} ({cx:g}, {cy:g}, r = {r:g}): "
                            "no plan can start or end there")

    # the planning box
    xs = [start_pose[0], goal_pose[0]] + [c[0] - c[2] for c in discs] + [c[0] + c[2] for c in discs]
    ys = [start_pose[1], goal_pose[1]] + [c[1] - c[2] for c in discs] + [c[1] + c[2] for c in discs]
    margin = max(BOX_MINIMUM, BOX_MARGIN * turning_radius) + clearance
    low = (min(xs) - margin, min(ys) - margin)
    high = (max(xs) + margin, max(ys) + margin)

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed))
    space = ob.DubinsStateSpace(float(turning_radius))
    bounds = ob.RealVectorBounds(2)
    for axis in (0, 1):
        bounds.setLow(axis, low[axis])
        bounds.setHigh(axis, high[axis])
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    information = setup.getSpaceInformation()
    extent = space.getMaximumExtent()
    information.setStateValidityCheckingResolution(min(0.5, CHECK_SPACING / extent))
    delta = information.getStateValidityCheckingResolution() * extent
    keep = [(cx, cy, (r + clearance + 0.5 * delta) ** 2) for cx, cy, r in discs]

    def valid(state) -> bool:
        x, y = state.getX(), state.getY()
        if not (low[0] <= x <= high[0] and low[1] <= y <= high[1]):
            return False
        for cx, cy, limit in keep:
            if (x - cx) ** 2 + (y - cy) ** 2 < limit:
                return False
        return True

    setup.setStateValidityChecker(valid)
    first, last = space.allocState(), space.allocState()
    for state, pose in ((first, start_pose), (last, goal_pose)):
        state.setX(pose[0])
        state.setY(pose[1])
        state.setYaw(pose[2])
    setup.setStartAndGoalStates(first, last)
    setup.setup()

    run_iterations, timed_out = 0, False
    began = time.perf_counter()
    if planner == "dubins":
        states = [start_pose, goal_pose]
        direct = space.distance(first, last)
        if direct > MAX_PLAN_POINTS * PLAN_SPACING:
            raise PlanError(f"the Dubins curve from start to goal is {direct:.6g} m long, more "
                            f"than the cap {MAX_PLAN_POINTS * PLAN_SPACING:g} m of a plan")
        if not information.checkMotion(first, last):
            raise PlanError(f"the Dubins curve from start to goal (radius {turning_radius:.6g} m) "
                            f"passes within the clearance {clearance:g} m of an obstacle or leaves "
                            'the planning box: use planner = "rrtstar"')
        elapsed = 0.0
    else:
        search = og.RRTstar(information)
        setup.setPlanner(search)
        deadline = time.monotonic() + float(time_limit)
        expired = [False]

        def stop() -> bool:
            if search.numIterations() >= iterations:
                return True
            if time.monotonic() >= deadline:
                expired[0] = True
                return True
            return False

        condition = ob.PlannerTerminationCondition(stop)
        status = setup.solve(condition)
        run_iterations, timed_out = int(search.numIterations()), expired[0]
        if not setup.haveExactSolutionPath():
            reason = (f"within the time limit {time_limit:g} s" if timed_out
                      else f"in {iterations} iterations")
            raise PlanError(f"no path from start to goal {reason} (RRT* over Dubins curves of "
                            f"radius {turning_radius:.6g} m, clearance {clearance:g} m; status: "
                            f"{status.asString()}): the goal may be unreachable around the "
                            "obstacles, or give more time/iterations")
        # OMPL's path simplification (shortcuts, vertex reduction: a fraction of a
        # millisecond here, far below its time budget, so deterministic too)
        setup.simplifySolution(SIMPLIFY_TIME)
        elapsed = time.perf_counter() - began
        solution = setup.getSolutionPath()
        states = [(s.getX(), s.getY(), s.getYaw()) for s in
                  (solution.getState(i) for i in range(solution.getStateCount()))]
        del solution, condition, search
    points, headings, curvatures, length = _densify(space, states)
    del setup, information, space, bounds, first, last
    plan = PlannedPath(points, headings, curvatures, length, elapsed, planner,
                       float(turning_radius), np.array(states), run_iterations, timed_out)
    least = plan.clearance(discs)
    if discs and least < clearance - 1e-9:
        raise PlanError(f"internal: the planned path comes within {least:.6g} m of an obstacle, "
                        f"less than the clearance {clearance:g} m")
    return plan


def _densify(space, states: list[tuple[float, float, float]]):
    """The Dubins curves joining ``states``, sampled at most PLAN_SPACING apart: points,
    headings (unwrapped), the curvature of each piece, and the total Dubins length."""
    a, b, out = space.allocState(), space.allocState(), space.allocState()
    points, headings, curvatures = [states[0][:2]], [states[0][2]], []
    total = 0.0
    for (x0, y0, h0), (x1, y1, h1) in zip(states, states[1:]):
        a.setX(x0), a.setY(y0), a.setYaw(h0)
        b.setX(x1), b.setY(y1), b.setYaw(h1)
        length = space.distance(a, b)
        total += length
        n = max(1, int(math.ceil(length / PLAN_SPACING)))
        if len(points) + n > MAX_PLAN_POINTS:
            raise PlanError(f"the planned path ({total:.6g} m and more) needs more than "
                            f"{MAX_PLAN_POINTS} points")
        piece = length / n
        for k in range(1, n + 1):
            space.interpolate(a, b, k / n, out)
            turn = (out.getYaw() - headings[-1] + math.pi) % (2.0 * math.pi) - math.pi
            headings.append(headings[-1] + turn)
            points.append((out.getX(), out.getY()))
            curvatures.append(turn / piece if piece > 0.0 else 0.0)
        points[-1] = (x1, y1)
    return (np.array(points, dtype=float), np.array(headings, dtype=float),
            np.array(curvatures, dtype=float), float(total))
