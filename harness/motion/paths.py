"""Reference paths in the plane: lines, circles, polylines and cubic splines (issue 19).

SI units: positions and arc lengths [m], angles [rad], curvature [1/m].  Every path is
parameterised by its arc length ``s`` from its start, ``0 <= s <= length``; a *closed* path
(a circle, or a polyline/spline whose last point repeats its first) wraps ``s`` modulo its
length; an *open* one is extended beyond its ends by the straight rays along its end
tangents (so a line-of-sight point past the end, and the cross-track error there, are
defined).

For a point ``p`` the :meth:`ReferencePath.project` method gives the closest point
``r(s*)`` and:

* ``heading``: the tangent's angle ``psi(s*)`` [rad];
* ``curvature``: the signed curvature ``kappa(s*)`` [1/m] (> 0 turning left, ccw);
* ``cross_track``: the signed distance ``e = (p - r(s*)) . n``, ``n = (-sin psi, cos psi)``
  the left normal [m] (> 0 when ``p`` is left of the path).

With ``near`` (an arc length) and ``window`` the search is restricted to
``|s - near| <= window`` (modulo the length on a closed path): a follower that keeps its last
``s`` never jumps to the other branch where a figure-eight crosses itself.

Constructors: :func:`line_path`, :func:`circle_path`, :func:`polyline_path` and
:func:`spline_path` (a C2 cubic spline through the points, parameterised by chord length;
periodic when closed).  Projections on lines, circles and polylines are exact; on a spline,
a nearest point of a dense table (``SPLINE_SAMPLES`` per piece) refined by Newton's method
on ``(r(u) - p) . r'(u) = 0``, and the arc length by 5-point Gauss-Legendre quadrature per
table interval (relative error ~1e-12 for the smooth pieces of a scenario's spline).

Why this module is long: the four kinds share one projection (the window, the end rays, the
signed cross-track) and each brings its exact geometry; the spline's arc-length tables and
their Newton refinements are what make its projection both exact and cheap per step.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import PathError
from .splines import cubic_spline

__all__ = ["Projection", "ReferencePath", "PolylinePath", "CirclePath", "SplinePath",
           "line_path", "circle_path", "polyline_path", "spline_path", "MAX_PATH_POINTS"]

#: Most points a polyline or spline may have (a user's file is hostile).
MAX_PATH_POINTS = 10_000
#: Largest |coordinate| and radius [m] (beyond, lengths and distances lose their meaning).
MAX_COORDINATE = 1e9
#: Table samples per spline piece (for the nearest-point search and the arc length).
SPLINE_SAMPLES = 32
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(5)
_GAUSS_X_LIST, _GAUSS_W_LIST = _GAUSS_X.tolist(), _GAUSS_W.tolist()


@dataclass(frozen=True)
class Projection:
    """The closest point of a path to a point ``p`` (see the module notes).

    Attributes: s [m] (arc length, in [0, length]); x, y [m] (the path's point);
    heading [rad]; curvature [1/m]; cross_track [m] (signed, > 0 left); along [m] (the
    distance past the nearer end along its ray for an open path, < 0 before the start,
    > 0 after the end, 0 on the path).
    """

    s: float
    x: float
    y: float
    heading: float
    curvature: float
    cross_track: float
    along: float = 0.0


def _checked_points(points: object, minimum: int, what: str) -> NDArray[np.float64]:
    try:
        array = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise PathError(f"{what}: points must be [x, y] pairs of numbers, got {points!r}"[:200]) from None
    if array.ndim != 2 or array.shape[1] != 2:
        raise PathError(f"{what}: points must be [x, y] pairs, got shape {array.shape}")
    if array.shape[0] < minimum:
        raise PathError(f"{what}: needs at least {minimum} points, got {array.shape[0]}")
    if array.shape[0] > MAX_PATH_POINTS:
        raise PathError(f"{what}: {array.shape[0]} points, more than the cap {MAX_PATH_POINTS}")
    if not np.all(np.isfinite(array)):
        raise PathError(f"{what}: points must be finite numbers")
    if np.max(np.abs(array)) > MAX_COORDINATE:
        raise PathError(f"{what}: coordinates must lie within +-{MAX_COORDINATE:g} m")
    steps = np.hypot(*np.diff(array, axis=0).T)
    if np.any(steps == 0.0):
        k = int(np.flatnonzero(steps == 0.0)[0])
        raise PathError(f"{what}: point {k + 1} repeats point {k} ({array[k].tolist()})")
    return array


class ReferencePath:
    """A path parameterised by arc length (use the constructors; see the module notes)."""

    kind = ""
    length: float
    closed: bool
    #: arc lengths where the segments (between consecutive points) begin [m]
    segment_starts: tuple[float, ...] = (0.0,)

    # -- what each kind defines -------------------------------------------------------------
    def _inside(self, s: float) -> tuple[float, float, float, float]:
        """(x, y, heading, curvature) at ``0 <= s <= length``."""
        raise NotImplementedError

    def _candidates(self, x: float, y: float, near: float | None = None,
                    window: float | None = None) -> list[tuple[float, float]]:
        """(s, distance) of local closest points (at least the global one, or the nearest
        within ``window`` of ``near`` when given: a kind may use the window to search less)."""
        raise NotImplementedError

    # -- common -------------------------------------------------------------------------------
    def wrap(self, s: float) -> float:
        """``s`` modulo the length on a closed path; unchanged on an open one."""
        return s % self.length if self.closed else s

    def pose(self, s: float) -> tuple[float, float, float, float]:
        """(x, y, heading, curvature) at arc length ``s`` (wrapped on a closed path; on the
        end rays, with curvature 0, beyond an open path's ends)."""
        s = self.wrap(float(s))
        if 0.0 <= s <= self.length:
            return self._inside(s)
        end = 0.0 if s < 0.0 else self.length
        x, y, heading, _ = self._inside(end)
        offset = s - end
        return x + offset * math.cos(heading), y + offset * math.sin(heading), heading, 0.0

    def point(self, s: float) -> tuple[float, float]:
        x, y, _, _ = self.pose(s)
        return x, y

    def heading(self, s: float) -> float:
        return self.pose(s)[2]

    def curvature(self, s: float) -> float:
        return self.pose(s)[3]

    def _distance_along(self, s: float, near: float) -> float:
        d = s - near
        if self.closed:
            d = (d + 0.5 * self.length) % self.length - 0.5 * self.length
        return d

    def project(self, x: float, y: float, near: float | None = None,
                window: float | None = None) -> Projection:
        """The closest point to ``(x, y)`` (within ``window`` of ``near`` when given)."""
        s, px, py, heading, curvature, cross, beyond = self.project_values(x, y, near, window)
        return Projection(s=s, x=px, y=py, heading=heading, curvature=curvature,
                          cross_track=cross, along=beyond)

    def project_values(self, x: float, y: float, near: float | None = None,
                       window: float | None = None) -> tuple[float, ...]:
        """:meth:`project` as the tuple ``(s, x, y, heading, curvature, cross_track, along)``
        of the :class:`Projection` fields (the follower's step needs no Projection)."""
        candidates = self._candidates(float(x), float(y), near, window)
        length, closed = self.length, self.closed
        if near is not None and window is not None:
            inside = []
            for c in candidates:   # abs(self._distance_along(c[0], near)) <= window
                d = c[0] - near
                if closed:
                    d = (d + 0.5 * length) % length - 0.5 * length
                if abs(d) <= window:
                    inside.append(c)
            if inside:
                candidates = inside
            else:   # the nearest point of the window's ends
                ends = [self.wrap(near - window), self.wrap(near + window)]
                if not closed:
                    ends = [min(max(e, 0.0), length) for e in ends]
                candidates = [(e, math.hypot(x - self.point(e)[0], y - self.point(e)[1]))
                              for e in ends]
        if not candidates:
            raise ValueError("min() arg is an empty sequence")   # as min() of none
        best = candidates[0]   # min(candidates, key=distance): the first of the nearest
        for c in candidates[1:]:
            if c[1] < best[1]:
                best = c
        # the closing point of a closed path is s = 0, never s = length
        s = best[0] % length if closed else best[0]
        px, py, heading, curvature = self._inside(s)
        dx, dy = x - px, y - py
        cos_h, sin_h = math.cos(heading), math.sin(heading)
        along = dx * cos_h + dy * sin_h
        beyond = 0.0
        if not closed and ((s <= 0.0 and along < 0.0) or (s >= length and along > 0.0)):
            beyond, curvature = along, 0.0
        cross = -dx * sin_h + dy * cos_h
        return s, px, py, heading, curvature, cross, beyond

    def track(self, x: Sequence[float], y: Sequence[float],
              window: float) -> list[Projection]:
        """Projections of successive points, each searched within ``window`` of the last
        one's ``s`` (the first globally): how a follower sees its progress."""
        result: list[Projection] = []
        near = None
        for xi, yi in zip(x, y):
            projection = self.project(xi, yi, near, window if near is not None else None)
            near = projection.s
            result.append(projection)
        return result

    def max_curvature(self) -> float:
        """The largest |curvature| [1/m] (exact for lines, polylines and circles; on 2001
        points of a spline)."""
        if self.kind == "circle":
            return abs(self._inside(0.0)[3])
        if self.kind != "spline":
            return 0.0
        return max(abs(self._inside(float(s))[3]) for s in np.linspace(0.0, self.length, 2001))

    def samples(self, spacing: float | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Points along the path (for plots), at most ``spacing`` [m] apart (default: the
        length / 400)."""
        step = spacing if spacing is not None else self.length / 400.0
        n = max(2, int(math.ceil(self.length / step)) + 1)
        s = np.linspace(0.0, self.length, n)
        points = np.array([self._inside(float(v))[:2] for v in s])
        return points[:, 0], points[:, 1]


class PolylinePath(ReferencePath):
    """Straight segments through ``points`` (closed when the last point repeats the first);
    the curvature is 0 on every segment (the corners are not smoothed)."""

    kind = "polyline"

    def __init__(self, points: Sequence[Sequence[float]], *, what: str = "polyline") -> None:
        self.points = _checked_points(points, 2, what)
        self.closed = self.points.shape[0] > 2 and bool(np.all(self.points[0] == self.points[-1]))
        delta = np.diff(self.points, axis=0)
        self._lengths = np.hypot(delta[:, 0], delta[:, 1])
        self._starts = np.concatenate([[0.0], np.cumsum(self._lengths)])
        self.length = float(self._starts[-1])
        self._headings = np.arctan2(delta[:, 1], delta[:, 0])
        self._unit = delta / self._lengths[:, None]
        #: arc lengths where the segments begin [m]
        self.segment_starts = tuple(self._starts[:-1].tolist())
        # the pieces' columns, contiguous (the projection's arrays) and as lists (_inside)
        middle = 0.5 * (self.points[:-1] + self.points[1:])
        self._middle_x, self._middle_y = (np.ascontiguousarray(middle[:, i]) for i in (0, 1))
        self._half_length = 0.5 * float(np.max(self._lengths))
        self._scale = 1.0 + float(np.max(np.abs(self.points)))
        self._starts_list, self._length_list = self._starts.tolist(), self._lengths.tolist()
        self._piece_list = list(zip(self.points[:-1, 0].tolist(), self.points[:-1, 1].tolist(),
                                    self._unit[:, 0].tolist(), self._unit[:, 1].tolist(),
                                    self._headings.tolist()))

    def _piece(self, s: float) -> int:
        """Index of the piece holding ``s`` (the first/last piece before/after the ends)."""
        k = bisect.bisect_right(self._starts_list, s) - 1
        last = len(self._piece_list) - 1
        return 0 if k < 0 else (last if k > last else k)

    def _inside(self, s: float) -> tuple[float, float, float, float]:
        k = self._piece(s)
        offset = s - self._starts_list[k]
        px, py, ux, uy, heading = self._piece_list[k]
        return px + offset * ux, py + offset * uy, heading, 0.0

    def _candidates(self, x: float, y: float, near: float | None = None,
                    window: float | None = None) -> list[tuple[float, float]]:
        """The one candidate :meth:`project` would choose among all the pieces' closest
        points: the nearest (the first of equals), among those within ``window`` of ``near``
        when given (none if no piece's is, and :meth:`project` takes the window's ends).

        Per piece ``k``: the foot ``t`` of the perpendicular clipped to ``[0, L_k]``, its arc
        length ``s = start_k + t`` and its distance (``np.hypot``).  A plan has thousands of
        pieces and the follower projects at every step, so only the pieces that can win are
        measured: those that can reach the window (an open path's, from the piece holding
        ``near - window`` to the one holding ``near + window``), and among them those whose
        lower bound ``|p - midpoint_k| - max_j L_j / 2`` is within the distance of the piece
        with the nearest midpoint (if that piece's closest point is in the window; else all
        of them are measured)."""
        piece_list, starts, lengths = self._piece_list, self._starts_list, self._length_list
        closed, total = self.closed, self.length
        lo, hi = 0, len(piece_list)
        windowed = near is not None and window is not None
        if windowed and not closed:   # self._piece(near -+ window), written out
            last = hi - 1
            k = bisect.bisect_right(starts, near - window) - 1
            lo = max((0 if k < 0 else (last if k > last else k)) - 1, 0)
            k = bisect.bisect_right(starts, near + window) - 1
            hi = min((0 if k < 0 else (last if k > last else k)) + 2, hi)
        dx = x - self._middle_x[lo:hi]
        dy = y - self._middle_y[lo:hi]
        dx *= dx
        dy *= dy
        dx += dy   # squared distances of the midpoints
        nearest = lo + int(dx.argmin())
        s, fx, fy = self._foot(nearest, x, y)
        if windowed:
            along = s - near   # self._distance_along(s, near)
            if closed:
                along = (along + 0.5 * total) % total - 0.5 * total
        if windowed and abs(along) > window:
            pieces: Sequence[int] = range(lo, hi)
        else:   # + a margin for the rounding of the bounds and the distances
            bound = math.hypot(fx, fy) * (1.0 + 1e-9) + 1e-9 * self._scale + self._half_length
            pieces = (lo + (dx <= bound * bound).nonzero()[0]).tolist()
        arcs, gaps_x, gaps_y = [], [], []   # self._foot(k, x, y) of each, written out
        for k in pieces:
            px, py, ux, uy, _ = piece_list[k]
            t = (x - px) * ux + (y - py) * uy
            length = lengths[k]
            t = 0.0 if t < 0.0 else (length if t > length else t)
            arcs.append(starts[k] + t)
            gaps_x.append(x - (px + t * ux))
            gaps_y.append(y - (py + t * uy))
        best: tuple[float, float] | None = None
        for s, d in zip(arcs, np.hypot(gaps_x, gaps_y).tolist()):
            if best is None or d < best[1]:
                if windowed:
                    along = s - near
                    if closed:
                        along = (along + 0.5 * total) % total - 0.5 * total
                    if not abs(along) <= window:
                        continue
                best = (s, d)
        return [] if best is None or not math.isfinite(best[1]) else [best]

    def _foot(self, k: int, x: float, y: float) -> tuple[float, float, float]:
        """(s, x - foot_x, y - foot_y) of the closest point of piece ``k`` to ``(x, y)``."""
        px, py, ux, uy, _ = self._piece_list[k]
        t = (x - px) * ux + (y - py) * uy
        length = self._length_list[k]
        t = 0.0 if t < 0.0 else (length if t > length else t)
        return self._starts_list[k] + t, x - (px + t * ux), y - (py + t * uy)


class CirclePath(ReferencePath):
    """A circle of ``radius`` about ``center``, run ``ccw`` or ``cw`` from the point at polar
    angle ``start_angle`` (default: the bottom point for ccw, the top for cw, so a circle
    centred at ``(0, R)`` ccw starts at the origin heading along +x)."""

    kind = "circle"
    closed = True

    def __init__(self, center: Sequence[float], radius: float, direction: str = "ccw",
                 start_angle: float | None = None) -> None:
        try:
            cx, cy = (float(v) for v in center)
        except (TypeError, ValueError):
            raise PathError(f"circle: center must be [x, y], got {center!r}"[:200]) from None
        if not (math.isfinite(cx) and math.isfinite(cy)) or max(abs(cx), abs(cy)) > MAX_COORDINATE:
            raise PathError(f"circle: center must be finite, within +-{MAX_COORDINATE:g} m, "
                            f"got {[cx, cy]!r}")
        if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not (
                math.isfinite(radius) and 0.0 < radius <= MAX_COORDINATE):
            raise PathError(f"circle: radius must be a number in (0, {MAX_COORDINATE:g}] m, got {radius!r}")
        if direction not in ("ccw", "cw"):
            raise PathError(f'circle: direction must be "ccw" or "cw", got {direction!r}')
        self.center = (cx, cy)
        self.radius = float(radius)
        self.direction = direction
        self.sign = 1.0 if direction == "ccw" else -1.0
        self.start_angle = (-self.sign * 0.5 * math.pi if start_angle is None
                            else float(start_angle))
        self.length = 2.0 * math.pi * self.radius
        self.segment_starts = (0.0,)

    def _inside(self, s: float) -> tuple[float, float, float, float]:
        angle = self.start_angle + self.sign * s / self.radius
        x = self.center[0] + self.radius * math.cos(angle)
        y = self.center[1] + self.radius * math.sin(angle)
        return x, y, angle + self.sign * 0.5 * math.pi, self.sign / self.radius

    def _candidates(self, x: float, y: float, near: float | None = None,
                    window: float | None = None) -> list[tuple[float, float]]:
        dx, dy = x - self.center[0], y - self.center[1]
        angle = math.atan2(dy, dx) if (dx or dy) else self.start_angle
        s = ((angle - self.start_angle) * self.sign) % (2.0 * math.pi) * self.radius
        return [(s, abs(math.hypot(dx, dy) - self.radius))]


class SplinePath(ReferencePath):
    """The C2 cubic spline through ``points`` (chord-length parameter ``u``; periodic when the
    last point repeats the first, else natural end conditions)."""

    kind = "spline"

    def __init__(self, points: Sequence[Sequence[float]]) -> None:
        self.points = _checked_points(points, 3, "spline")
        self.closed = bool(np.all(self.points[0] == self.points[-1]))
        if self.closed and self.points.shape[0] < 4:
            raise PathError("spline: a closed spline needs at least 3 distinct points")
        chords = np.hypot(*np.diff(self.points, axis=0).T)
        knots = np.concatenate([[0.0], np.cumsum(chords)])
        spline = cubic_spline(knots, self.points, "periodic" if self.closed else "natural")
        self._knots = knots.tolist()
        # per piece: (cx3, cx2, cx1, cx0, cy3, cy2, cy1, cy0), value = ((c3 t + c2) t + c1) t + c0
        self._pieces = [tuple(float(v) for v in (*spline.c[:, k, 0], *spline.c[:, k, 1]))
                        for k in range(knots.size - 1)]
        # per piece: its value's and derivatives' factors (3 c3, 2 c2, 6 c3 for x, then y):
        # the products _eval forms first, so x' = (3 c3 t + 2 c2) t + c1 to the bit
        self._factors = [(a3, a2, a1, a0, 3.0 * a3, 2.0 * a2, 6.0 * a3,
                          b3, b2, b1, b0, 3.0 * b3, 2.0 * b2, 6.0 * b3)
                         for a3, a2, a1, a0, b3, b2, b1, b0 in self._pieces]
        pieces = knots.size - 1
        self._u = np.linspace(0.0, knots[-1], pieces * SPLINE_SAMPLES + 1)
        xy = spline(self._u)
        self._table_x, self._table_y = (np.ascontiguousarray(xy[:, i]) for i in (0, 1))
        self._scale = 1.0 + float(np.max(np.abs(xy)))
        # arc length of each table interval by 5-point Gauss-Legendre
        a, b = self._u[:-1], self._u[1:]
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        nodes = mid[:, None] + half[:, None] * _GAUSS_X[None, :]
        speed = np.hypot(*np.moveaxis(spline.derivative()(nodes), -1, 0))
        pieces_length = half * (speed @ _GAUSS_W)
        self._s = np.concatenate([[0.0], np.cumsum(pieces_length)])
        self._s_list = self._s.tolist()
        self._u_list = self._u.tolist()
        #: the longest table interval [m] (how far a refinement can move from its sample)
        self._table_step = float(np.max(np.diff(self._s)))
        self.length = float(self._s[-1])
        #: arc lengths of the points (where the spline's pieces begin) [m]
        self.segment_starts = tuple(self._s[:-1:SPLINE_SAMPLES].tolist())
        self._u_of = {}   # s -> u of the last projections (saves the inversion of s(u))
        #: (runs, their table indices, x, y) of the last window that wrapped (_candidates)
        self._joined: tuple = ((), [], None, None)

    def _eval(self, u: float) -> tuple[float, float, float, float, float, float]:
        """(x, y, x', y', x'', y'') at ``u`` (d/du), in plain floats."""
        knots = self._knots
        k = min(max(bisect.bisect_right(knots, u) - 1, 0), len(self._pieces) - 1)
        t = u - knots[k]
        a3, a2, a1, a0, b3, b2, b1, b0 = self._pieces[k]
        return (((a3 * t + a2) * t + a1) * t + a0, ((b3 * t + b2) * t + b1) * t + b0,
                (3.0 * a3 * t + 2.0 * a2) * t + a1, (3.0 * b3 * t + 2.0 * b2) * t + b1,
                6.0 * a3 * t + 2.0 * a2, 6.0 * b3 * t + 2.0 * b2)

    def _speed(self, u: float) -> float:
        """|r'(u)| (the same arithmetic as :meth:`_eval`'s derivatives)."""
        knots = self._knots
        k = min(max(bisect.bisect_right(knots, u) - 1, 0), len(self._pieces) - 1)
        t = u - knots[k]
        a3, a2, a1, _, b3, b2, b1, _ = self._pieces[k]
        return math.hypot((3.0 * a3 * t + 2.0 * a2) * t + a1, (3.0 * b3 * t + 2.0 * b2) * t + b1)

    def _s_of_u(self, u: float) -> float:
        u_list = self._u_list
        k, last = bisect.bisect_right(u_list, u) - 1, len(u_list) - 2
        k = 0 if k < 0 else (last if k > last else k)
        a = u_list[k]
        half = 0.5 * (u - a)
        total = 0.0
        knots, factors, last, hypot = self._knots, self._factors, len(self._pieces) - 1, math.hypot
        bisect_right = bisect.bisect_right
        for node, weight in zip(_GAUSS_X_LIST, _GAUSS_W_LIST):   # weight * self._speed(v)
            v = a + half + half * node
            j = bisect_right(knots, v) - 1
            j = 0 if j < 0 else (last if j > last else j)
            t = v - knots[j]
            _, _, a1, _, a3, a2, _, _, _, b1, _, b3, b2, _ = factors[j]   # 3 c3, 2 c2
            total += weight * hypot((a3 * t + a2) * t + a1, (b3 * t + b2) * t + b1)
        return self._s_list[k] + half * total

    def _u_of_s(self, s: float) -> float:
        cached = self._u_of.get(s)
        if cached is not None:
            return cached
        k = min(max(bisect.bisect_right(self._s_list, s) - 1, 0), len(self._s_list) - 2)
        span = self._s_list[k + 1] - self._s_list[k]
        u = self._u_list[k] + (self._u_list[k + 1] - self._u_list[k]) * (s - self._s_list[k]) / span
        for _ in range(3):   # Newton on s(u) = s
            u -= (self._s_of_u(u) - s) / self._speed(u)
        return min(max(u, self._u_list[0]), self._u_list[-1])

    def _inside(self, s: float) -> tuple[float, float, float, float]:
        x, y, dx, dy, ddx, ddy = self._eval(self._u_of_s(s))
        speed2 = dx * dx + dy * dy
        return x, y, math.atan2(dy, dx), (dx * ddy - dy * ddx) / speed2 ** 1.5

    def _candidates(self, x: float, y: float, near: float | None = None,
                    window: float | None = None) -> list[tuple[float, float]]:
        """The table's local minima of the distance (inside the window when given), the two
        nearest refined by Newton's method within their neighbouring samples.

        The second is not refined when it cannot be chosen: the first (the nearest sample)
        is inside the window and is the only local minimum among the samples within the
        first's refined distance plus the longest table interval (how far a refinement can
        move from its sample).  Else every local minimum is found (:meth:`_two_minima`)."""
        s_list = self._s_list
        n = len(s_list)
        runs = [(0, n)]
        length = self.length
        if near is not None and window is not None and 2.0 * window < length:
            # only the table inside the window (two runs where a closed path wraps)
            lo, hi = near - window, near + window
            runs = []
            for a, b in (((lo, hi),) if not self.closed else
                         ((lo, hi), (lo - length, hi - length), (lo + length, hi + length))):
                i = bisect.bisect_left(s_list, a)
                j = bisect.bisect_right(s_list, b)
                if i < j:
                    runs.append((i, j))
            runs = runs or [(0, n)]
        if len(runs) == 1:
            i, j = runs[0]
            index: Sequence[int] = range(i, j)
            distance = np.hypot(self._table_x[i:j] - x, self._table_y[i:j] - y)
        else:   # the runs' samples in order (as the table indexed by their indices)
            key = tuple(runs)
            if self._joined[0] != key:   # the window wraps for many steps in a row
                self._joined = (key, [k for i, j in runs for k in range(i, j)],
                                np.concatenate([self._table_x[i:j] for i, j in runs]),
                                np.concatenate([self._table_y[i:j] for i, j in runs]))
            _, index, joined_x, joined_y = self._joined
            distance = np.hypot(joined_x - x, joined_y - y)
        self._u_of = {}
        count = distance.size
        first = int(distance.argmin())
        s, d = self._refined(index[first], x, y)
        if near is None or window is None or abs(self._distance_along(s, near)) <= window:
            bound = d * (1.0 + 1e-9) + 1e-9 * self._scale + self._table_step
            values = distance.tolist()
            lo = hi = first   # the run of samples within the bound about the first
            while lo > 0 and values[lo - 1] <= bound and values[lo - 1] > values[lo]:
                lo -= 1
            while hi < count - 1 and values[hi + 1] <= bound and values[hi + 1] > values[hi]:
                hi += 1
            # (the run's samples are within the bound when the first is, so every other
            # sample is beyond it when the run holds all those within: the neighbours too)
            if values[first] <= bound and int(np.count_nonzero(distance <= bound)) == hi - lo + 1:
                # strictly down to the first, strictly up after, every other sample beyond
                # the bound: no other minimum there
                return [(s, d)]
        order = self._two_minima(distance).tolist()
        if order[0] != first:   # a tie for the nearest sample: measure both afresh
            self._u_of = {}
            return [self._refined(index[k], x, y) for k in order]
        return [(s, d)] + [self._refined(index[k], x, y) for k in order[1:]]

    @staticmethod
    def _two_minima(distance: NDArray[np.float64]) -> NDArray[np.intp]:
        """Positions of the two smallest local minima of ``distance`` (the nearest first)."""
        left = np.concatenate([[np.inf], distance[:-1]])
        right = np.concatenate([distance[1:], [np.inf]])
        minima = np.flatnonzero((distance <= left) & (distance <= right))
        return minima[np.argsort(distance[minima])[:2]]

    def _refined(self, k: int, x: float, y: float) -> tuple[float, float]:
        """(s, distance) of the closest point to ``(x, y)`` by Newton's method from table
        sample ``k``, kept within its neighbouring samples.  On a closed spline the first and
        the last sample are one point, whose neighbours lie on both sides of the seam: both
        sides are refined and the nearer kept (else a point just before the seam would be
        projected onto the seam itself)."""
        last = len(self._u_list) - 1
        if self.closed and k in (0, last):
            before, after = self._refined_from(last, x, y), self._refined_from(0, x, y)
            return before if before[1] < after[1] else after
        return self._refined_from(k, x, y)

    def _refined_from(self, k: int, x: float, y: float) -> tuple[float, float]:
        u_list, knots, factors = self._u_list, self._knots, self._factors
        n, last = len(u_list), len(self._pieces) - 1
        bisect_right = bisect.bisect_right
        u = u_list[k]
        lo, hi = u_list[max(k - 1, 0)], u_list[min(k + 1, n - 1)]
        for _ in range(8):   # Newton on f(u) = (r(u) - p) . r'(u) = 0 (self._eval written out)
            j = bisect_right(knots, u) - 1
            j = 0 if j < 0 else (last if j > last else j)
            t = u - knots[j]
            a3, a2, a1, a0, a3x3, a2x2, a3x6, b3, b2, b1, b0, b3x3, b2x2, b3x6 = factors[j]
            rx = (((a3 * t + a2) * t + a1) * t + a0) - x
            ry = (((b3 * t + b2) * t + b1) * t + b0) - y
            dx, dy = (a3x3 * t + a2x2) * t + a1, (b3x3 * t + b2x2) * t + b1
            f = rx * dx + ry * dy
            df = dx * dx + dy * dy + rx * (a3x6 * t + a2x2) + ry * (b3x6 * t + b2x2)
            if df <= 0.0:
                break
            u_new = u - f / df   # min(max(u - f / df, lo), hi)
            u_new = lo if lo > u_new else u_new
            u_new = hi if hi < u_new else u_new
            size = abs(u)
            done = abs(u_new - u) <= 1e-13 * (size if size > 1.0 else 1.0)
            u = u_new
            if done:
                break
        j = bisect_right(knots, u) - 1
        j = 0 if j < 0 else (last if j > last else j)
        t = u - knots[j]
        a3, a2, a1, a0, _, _, _, b3, b2, b1, b0, _, _, _ = factors[j]
        px, py = ((a3 * t + a2) * t + a1) * t + a0, ((b3 * t + b2) * t + b1) * t + b0
        s = self._s_of_u(u)
        self._u_of[s] = u
        return s, math.hypot(px - x, py - y)


def line_path(start: Sequence[float], end: Sequence[float]) -> PolylinePath:
    """The straight line from ``start`` to ``end`` (extended beyond both by its rays)."""
    path = PolylinePath([start, end], what="line")
    path.kind = "line"
    return path


def circle_path(center: Sequence[float], radius: float, direction: str = "ccw",
                start_angle: float | None = None) -> CirclePath:
    """A circle (see :class:`CirclePath`)."""
    return CirclePath(center, radius, direction, start_angle)


def polyline_path(points: Sequence[Sequence[float]]) -> PolylinePath:
    """Straight segments through ``points`` ``[[x, y], ...]`` [m] (e.g. a planned path)."""
    return PolylinePath(points)


def spline_path(points: Sequence[Sequence[float]]) -> SplinePath:
    """The cubic spline through ``points`` (closed when the last point repeats the first)."""
    return SplinePath(points)
