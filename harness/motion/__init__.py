"""Motion: reference paths, the averaged (turning-orbit) model and path following (issue 19).

* :mod:`~harness.motion.paths`: lines, circles, polylines and splines by arc length, with
  closest points, tangents, signed curvature and cross-track errors;
* :mod:`~harness.motion.turning`: the periodic orbits under ``A sin(Omega t) + T_b`` (mean
  yaw rate, radius, the inverse for ``T_b``) and the cached map over ``(A, T_b)``;
* :mod:`~harness.motion.guidance`: the path follower (curvature feedforward + line-of-sight
  guidance on the period means);
* :mod:`~harness.motion.planning`: planning from a start pose to a goal pose around disc
  obstacles (Dubins curves, RRT*; OMPL).
"""
from .guidance import PathFollower, ScheduledFeedforward
from .paths import (CirclePath, PolylinePath, Projection, ReferencePath, SplinePath, circle_path,
                    line_path, polyline_path, spline_path)
from .planning import PlannedPath, PlannedPolyline, minimum_turning_radius, plan_path
from .turning import AveragedModel, TurningOrbit, averaged_model, cache_folder, solve_bias, turning_orbit

__all__ = ["PathFollower", "ScheduledFeedforward", "CirclePath", "PolylinePath", "Projection",
           "ReferencePath", "SplinePath", "circle_path", "line_path", "polyline_path", "spline_path",
           "AveragedModel", "TurningOrbit", "averaged_model", "cache_folder", "solve_bias",
           "turning_orbit", "PlannedPath", "PlannedPolyline", "plan_path", "minimum_turning_radius"]
