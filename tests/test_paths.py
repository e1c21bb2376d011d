"""Reference paths (harness.motion.paths) against exact geometry, and the [path] table of a
scenario file: every bad key is one line naming it, exit status 2, nothing written (the CLI's
main(), in process, as in tests/test_scenario_hostile.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from harness.errors import PathError
from harness.motion import circle_path, line_path, polyline_path, spline_path
from harness.cli.main import main


def test_circle_projection_is_exact():
    path = circle_path([0.0, 15.0], 15.0, "ccw")
    assert path.closed and path.length == pytest.approx(2 * math.pi * 15.0, rel=1e-15)
    assert path.pose(0.0)[:3] == pytest.approx((0.0, 0.0, 0.0), abs=1e-15)
    for angle, distance in [(0.3, 14.0), (2.0, 16.5), (-2.5, 15.2)]:
        x, y = distance * math.cos(angle), 15.0 + distance * math.sin(angle)
        p = path.project(x, y)
        assert p.cross_track == pytest.approx(15.0 - distance, abs=1e-12)   # inside = left
        assert math.hypot(p.x, p.y - 15.0) == pytest.approx(15.0, rel=1e-15)
        assert p.curvature == 1 / 15.0
        assert p.s == pytest.approx(((angle + math.pi / 2) % (2 * math.pi)) * 15.0, rel=1e-12)
    clockwise = circle_path([0.0, -5.0], 5.0, "cw")
    p = clockwise.project(1.0, -1.0)
    assert clockwise.pose(0.0)[:3] == pytest.approx((0.0, 0.0, 0.0), abs=1e-15)
    # inside a clockwise circle is right of it
    assert p.curvature == -0.2 and p.cross_track == pytest.approx(math.hypot(1, 4) - 5.0, abs=1e-12)


def test_polyline_projection_corners_and_end_rays():
    path = polyline_path([[0, 0], [10, 0], [10, 10]])
    assert not path.closed and path.length == 20.0 and path.segment_starts == (0.0, 10.0)
    p = path.project(5.0, 1.0)
    assert (p.s, p.x, p.y, p.cross_track, p.heading) == (5.0, 5.0, 0.0, 1.0, 0.0)
    p = path.project(12.0, 12.0)   # past the end: on the end ray
    assert (p.s, p.along) == (20.0, 2.0) and p.cross_track == pytest.approx(-2.0, abs=1e-15)
    assert path.point(25.0) == pytest.approx((10.0, 15.0), abs=1e-15)
    p = path.project(-3.0, -1.0)   # before the start
    assert (p.s, p.along, p.cross_track) == (0.0, -3.0, -1.0)
    line = line_path([0, 0], [3, 4])
    assert line.kind == "line" and line.length == 5.0
    assert line.project(4.0, -3.0).cross_track == pytest.approx(-5.0, abs=1e-14)


def test_spline_through_circle_points_has_the_circle_geometry():
    radius, n = 10.0, 64
    angles = 2 * math.pi * np.arange(n + 1) / n - math.pi / 2
    points = [[radius * math.cos(a), radius + radius * math.sin(a)] for a in angles]
    points[-1] = points[0]
    path = spline_path(points)
    assert path.closed
    assert path.length == pytest.approx(2 * math.pi * radius, rel=1e-6)
    s = np.linspace(0.0, path.length, 97)[:-1]
    curvature = np.array([path.curvature(float(v)) for v in s])
    # a cubic's curvature error on chords h is ~ (h / R)^2 / 12 = 8e-4 here
    h = 2 * radius * math.sin(math.pi / n)
    np.testing.assert_allclose(curvature, 1 / radius, rtol=1.1 * (h / radius) ** 2 / 12)
    # the points are on the path at the arc lengths of their pieces
    for k, start in enumerate(path.segment_starts):
        assert path.point(start) == pytest.approx(points[k], abs=1e-9)
    p = path.project(0.0, 2 * radius + 1.0)   # outside the top: right of a ccw path
    assert p.cross_track == pytest.approx(-1.0, abs=1e-6)
    assert p.heading % (2 * math.pi) == pytest.approx(math.pi, abs=1e-6)


def test_tracking_keeps_its_branch_where_a_figure_eight_crosses_itself():
    import tomllib
    from helpers.paths import ROOT

    points = tomllib.loads((ROOT / "scenarios" / "figure-eight.toml").read_text())["path"]["points"]
    path = spline_path(points)
    s = np.linspace(0.0, 2 * path.length, 800)
    poses = [path.pose(float(v)) for v in s]   # 0.2 m left of the path
    xs = [x - 0.2 * math.sin(heading) for x, _, heading, _ in poses]
    ys = [y + 0.2 * math.cos(heading) for _, y, heading, _ in poses]
    track = path.track(xs, ys, window=12.0)
    assert all(p.cross_track == pytest.approx(0.2, abs=1e-6) for p in track)
    unwrapped = np.unwrap(np.array([p.s for p in track]) * 2 * math.pi / path.length)
    progress = np.diff(unwrapped) * path.length / (2 * math.pi)
    assert np.all(progress > 0.0)   # never jumps back across the crossing
    assert unwrapped[-1] * path.length / (2 * math.pi) == pytest.approx(2 * path.length, abs=1e-6)


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_a_closed_spline_projects_across_its_seam(side):
    """Points just before and just after the seam of a closed spline (where its first and
    last table samples are one point): the projection is no farther than the nearest of
    40,001 points of the seam's neighbourhood (brute force), on the right side of the seam,
    with or without a window about the last projection (which lies on either side)."""
    import tomllib
    from helpers.paths import ROOT

    points = tomllib.loads((ROOT / "scenarios" / "figure-eight.toml").read_text())["path"]["points"]
    path = spline_path(points)
    fine = np.linspace(-0.3, 0.3, 40_001)
    curve = np.array([path.point(float(v)) for v in fine])
    for along in (1e-6, 1e-4, 1e-3, 0.05, 0.2):
        for offset in (-3e-3, -1e-4, 1e-4, 3e-3):
            x0, y0, heading, _ = path.pose(side * along)
            x = x0 - offset * math.sin(heading)
            y = y0 + offset * math.cos(heading)
            best = float(np.min(np.hypot(curve[:, 0] - x, curve[:, 1] - y)))
            for near in (None, path.wrap(-side * 0.01), path.wrap(side * 0.01)):
                p = path.project(x, y, near, None if near is None else 6.0)
                assert math.hypot(p.x - x, p.y - y) <= best + 1e-12
                assert abs(path._distance_along(p.s, side * along)) < 1e-6
                assert 0.0 <= p.s < path.length


def _nearest_piece(points, x, y, near=None, window=None, closed=False):
    """Brute force over every piece of a polyline: the closest point of each (the foot of
    the perpendicular clipped to the piece), kept if its arc length is within ``window`` of
    ``near``; the nearest kept one's (s, distance), or None."""
    best = None
    start = 0.0
    length = sum(math.dist(a, b) for a, b in zip(points, points[1:]))
    for a, b in zip(points, points[1:]):
        piece = math.dist(a, b)
        t = min(max(((x - a[0]) * (b[0] - a[0]) + (y - a[1]) * (b[1] - a[1])) / piece, 0.0), piece)
        fx, fy = a[0] + t * (b[0] - a[0]) / piece, a[1] + t * (b[1] - a[1]) / piece
        s, d = start + t, math.hypot(x - fx, y - fy)
        start += piece
        if near is not None:
            along = s - near
            if closed:
                along = (along + 0.5 * length) % length - 0.5 * length
            if abs(along) > window:
                continue
        if best is None or d < best[1] - 1e-12:
            best = (s, d)
    return best


@pytest.mark.parametrize("closed", [False, True])
def test_a_dense_polyline_projects_on_its_nearest_piece_within_the_window(closed):
    """A planned path's polyline (thousands of pieces: the projection measures only the pieces
    that can win) against the brute force over every piece, at points near and far from it,
    with and without a window; a spiral, so a far point has many nearly equal pieces."""
    turns = np.linspace(0.0, 5.0 * math.pi, 1500)
    points = np.column_stack([(3.0 + turns) * np.cos(turns), (3.0 + turns) * np.sin(turns)])
    if closed:
        points = np.vstack([points, points[:1]])
    path = polyline_path(points)
    listed = points.tolist()
    rng = np.random.default_rng(7)
    checked = 0
    for k in rng.integers(0, len(listed) - 1, 300).tolist():
        x, y = (np.array(listed[k]) + rng.normal(scale=rng.choice([0.05, 1.0, 6.0]), size=2)).tolist()
        near = float(rng.uniform(0.0, path.length))
        window = float(rng.choice([0.5, 5.0, 40.0]))
        for args in ((None, None), (near, window)):
            truth = _nearest_piece(listed, x, y, *args, closed=closed)
            p = path.project(x, y, *args)
            if truth is None:   # no piece's closest point in the window: the window's nearer end
                ends = [path.wrap(near - window), path.wrap(near + window)]
                ends = ends if closed else [min(max(e, 0.0), path.length) for e in ends]
                assert p.s in ends
                continue
            assert p.s == pytest.approx(truth[0], abs=1e-9)
            assert math.hypot(x - p.x, y - p.y) == pytest.approx(truth[1], abs=1e-9)
            checked += 1
    assert checked > 400


def test_spline_projection_is_the_nearest_point_within_the_window():
    """The figure-eight's spline against a brute force (every 2 cm of arc, then golden
    sections about the nearest sample in the window): the projection's distance is the least
    in the window and its arc length the brute force's, at points on both branches near the
    crossing and away from the path."""
    import tomllib
    from helpers.paths import ROOT

    points = tomllib.loads((ROOT / "scenarios" / "figure-eight.toml").read_text())["path"]["points"]
    path = spline_path(points)
    s_dense = np.arange(0.0, path.length, 2e-2)
    dense = np.array([path.point(float(v)) for v in s_dense])
    rng = np.random.default_rng(11)
    for s0 in rng.uniform(0.0, path.length, 40).tolist():
        x0, y0, heading, _ = path.pose(s0)
        offset = float(rng.uniform(-4.0, 4.0))
        x, y = x0 - offset * math.sin(heading), y0 + offset * math.cos(heading)
        near, window = path.wrap(s0 + float(rng.uniform(-2.0, 2.0))), 12.0
        along = (s_dense - near + 0.5 * path.length) % path.length - 0.5 * path.length
        inside = np.abs(along) <= window
        distance = np.hypot(dense[:, 0] - x, dense[:, 1] - y)
        k = int(np.flatnonzero(inside)[np.argmin(distance[inside])])
        def gap(s):
            return math.hypot(x - path.point(s)[0], y - path.point(s)[1])

        lo, hi = s_dense[k] - 2e-2, s_dense[k] + 2e-2   # golden sections about the nearest
        for _ in range(60):
            a, b = hi - 0.618 * (hi - lo), lo + 0.618 * (hi - lo)
            lo, hi = (lo, b) if gap(a) < gap(b) else (a, hi)
        p = path.project(x, y, near, window)
        assert math.hypot(x - p.x, y - p.y) == pytest.approx(gap(0.5 * (lo + hi)), abs=1e-9)
        assert abs((p.s - 0.5 * (lo + hi) + 0.5 * path.length) % path.length
                   - 0.5 * path.length) <= 1e-6


@pytest.mark.parametrize("build, words", [
    (lambda: polyline_path([[0, 0]]), "needs at least 2 points"),
    (lambda: polyline_path([[0, 0], [1, 1], [1, 1]]), "point 2 repeats point 1"),
    (lambda: spline_path([[0, 0], [1, float("nan")], [2, 0]]), "finite"),
    (lambda: spline_path([[0, 0], [1, 1], [0, 0]]), "closed spline needs at least 3"),
    (lambda: circle_path([0, 0], -1.0), "radius must be a number in (0, 1e+09] m"),
    (lambda: circle_path([0, 0], 1e300), "radius must be a number in (0, 1e+09] m"),
    (lambda: spline_path([[0, 0], [1e300, 1], [2, 0]]), "within +-1e+09 m"),
    (lambda: circle_path([0, 0], 1.0, "left"), 'direction must be "ccw" or "cw"'),
    (lambda: polyline_path([[0, 0]] * 20_000), "more than the cap"),
])
def test_bad_paths_raise_one_line(build, words):
    with pytest.raises(PathError) as caught:
        build()
    assert words in str(caught.value) and "\n" not in str(caught.value)


GOOD_PATH = """\
[scenario]
name = "p"
duration = 20.0

[forcing]
vnet = 0.2

[heading]
law = "pd"
torque_limit = 0.1

[path]
type = "circle"
center = [0.0, 15.0]
radius = 15.0
"""


@pytest.mark.parametrize("old, new, words", [
    ('type = "circle"', 'type = "circel"', 'path.type: unknown path type \'circel\''),
    ('center = [0.0, 15.0]\n', '', "path.center: missing (required for a circle)"),
    ("radius = 15.0", "radius = -2.0", "path.radius: must be > 0"),
    ("radius = 15.0", "radius = 1e300", "path.radius: circle: radius must be a number in (0, 1e+09] m"),
    ("center = [0.0, 15.0]", "center = [0.0, 1e200]", "path.center: circle: center must be finite, within"),
    ("radius = 15.0", 'radius = 15.0\ndirection = "up"', 'path.direction: must be "ccw" or "cw"'),
    ("radius = 15.0", "radius = 15.0\npoints = [[0, 0], [1, 0]]", "path.points: not a key of a circle"),
    ("radius = 15.0", "radius = 15.0\nlookahead = 0", "path.lookahead: must be > 0"),
    ("radius = 15.0", 'radius = 15.0\ncurvature_feedforward = "yes"',
     "path.curvature_feedforward: must be true or false"),
    ("radius = 15.0", "radius = 15.0\nspeed = [0.2, 0.3]", "path.speed: must be an array of 1 speeds"),
    ("radius = 15.0", "radius = 15.0\nspeed = [-0.2]", "path.speed: entry 0 must be a finite number > 0"),
    ("radius = 15.0", "radius = 15.0\nkappa = 1", "path.kappa: unknown key"),
    ('law = "pd"', 'law = "integral"', 'path.type: a path is followed by heading.law = "pd"'),
    ('type = "circle"\ncenter = [0.0, 15.0]\nradius = 15.0', 'type = "polyline"\npoints = [[0, 0], [0, 0]]',
     "path.points: polyline: point 1 repeats point 0"),
    ('type = "circle"\ncenter = [0.0, 15.0]\nradius = 15.0', 'type = "line"\npoints = [[0, 0], [1, 0], [2, 0]]',
     "path.points: a line takes 2 points"),
    ('type = "circle"\ncenter = [0.0, 15.0]\nradius = 15.0', 'type = "spline"',
     "path.points: missing (required for a spline)"),
])
def test_bad_path_tables_are_one_line_naming_the_key(tmp_path, capsys, old, new, words):
    assert old in GOOD_PATH
    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD_PATH.replace(old, new))
    out = tmp_path / "out"
    status = main(["run", str(bad), "--out", str(out)])
    lines = capsys.readouterr().err.splitlines()
    assert status == 2 and len(lines) == 1, lines
    assert lines[0].startswith(f"sleigh run: error: {bad}: ") and words in lines[0], lines[0]
    assert not out.exists()
