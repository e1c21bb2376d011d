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
