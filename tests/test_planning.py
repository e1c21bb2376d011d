"""Planning (harness.motion.planning, a scenario's [plan] table): the Dubins curve against the
closed-form CSC lengths of helpers.dubins, the RRT* plan keeps its clearance from every disc
(sampled every centimetre), the same seed gives the same plan (and another seed another),
the planned polyline's projection equals the plain polyline's, and an infeasible plan is one
line, exit 2, nothing written."""
from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pytest

from harness.errors import PlanError, ScenarioError
from harness.motion import PlannedPolyline, plan_path, polyline_path
from harness.scenarios import load_scenario
from helpers.dubins import csc_length, shortest_csc
from harness.regression.scenarios import compare_result
from helpers.paths import ROOT
from helpers.processes import environment, sleigh

GOALS = [((40.0, 20.0, math.pi / 2), 6.0),     # the around-obstacle scenario's
         ((30.0, -25.0, math.pi), 5.0),
         ((-30.0, 10.0, -math.pi / 2), 4.0),
         ((10.0, 35.0, 2.5), 3.0)]


@pytest.mark.parametrize("goal,radius", GOALS)
def test_dubins_length_is_the_closed_form_csc(goal, radius):
    start = (0.0, 0.0, 0.0)
    truth, word = shortest_csc(start, goal, radius)
    plan = plan_path(start, goal, turning_radius=radius, planner="dubins")
    assert plan.length == pytest.approx(truth, rel=1e-9), word
    # the polyline: from start to goal, its pieces' chords add up to the curve's length,
    # its curvatures are those of a CSC word (0 on the straight, 1/R on the arcs)
    assert np.allclose(plan.points[0], start[:2]) and np.allclose(plan.points[-1], goal[:2])
    assert (plan.headings[-1] - goal[2] + math.pi) % (2 * math.pi) - math.pi == pytest.approx(0, abs=1e-9)
    chords = np.sum(np.hypot(*np.diff(plan.points, axis=0).T))
    assert chords == pytest.approx(truth, rel=1e-4)
    assert np.max(np.hypot(*np.diff(plan.points, axis=0).T)) <= 0.1 + 1e-12
    kappa = np.abs(plan.curvatures)
    word_pieces = np.isclose(kappa, 0.0, atol=1e-9) | np.isclose(kappa, 1.0 / radius, rtol=1e-6)
    assert np.sum(~word_pieces) <= 2      # the pieces across the two joints of the word
    # the four words are different curves: the shortest is not an accident of one formula
    others = sorted(csc_length(start, goal, radius, w) for w in ("LSL", "RSR", "LSR", "RSL"))
    assert others[0] == truth and others[1] > truth


def test_straight_line_is_its_own_dubins_curve():
    plan = plan_path((1.0, 2.0, 0.5), (1.0 + 30 * math.cos(0.5), 2.0 + 30 * math.sin(0.5), 0.5),
                     turning_radius=2.0)
    assert plan.length == pytest.approx(30.0, rel=1e-12)
    assert np.all(plan.curvatures == pytest.approx(0.0, abs=1e-9))


DISCS = [(20.0, 10.0, 4.0), (32.0, 5.0, 2.5)]


def _dense_clearance(plan, discs) -> float:
    x, y = plan.reference_path().samples(0.01)
    return min(float(np.min(np.hypot(x - cx, y - cy))) - r for cx, cy, r in discs)


def test_rrtstar_keeps_the_clearance_from_every_disc():
    start, goal, clearance = (0.0, 0.0, 0.0), (40.0, 20.0, math.pi / 2), 2.0
    # the direct Dubins curve is blocked ...
    with pytest.raises(PlanError, match="passes within the clearance 2 m"):
        plan_path(start, goal, turning_radius=6.0, obstacles=DISCS, clearance=clearance)
    # ... RRT* goes around, every centimetre of it at least the clearance from every edge
    plan = plan_path(start, goal, turning_radius=6.0, obstacles=DISCS, clearance=clearance,
                     planner="rrtstar", iterations=150, seed=3)
    assert np.allclose(plan.points[-1], goal[:2])
    assert _dense_clearance(plan, DISCS) >= clearance
    assert plan.length >= shortest_csc(start, goal, 6.0)[0]
    assert plan.iterations == 150 and not plan.timed_out


def test_same_seed_same_plan_other_seed_other_plan(tmp_path):
    kwargs = dict(turning_radius=6.0, obstacles=DISCS, clearance=2.0, planner="rrtstar",
                  iterations=150)
    first = plan_path((0.0, 0.0, 0.0), (40.0, 20.0, math.pi / 2), seed=3, **kwargs)
    again = plan_path((0.0, 0.0, 0.0), (40.0, 20.0, math.pi / 2), seed=3, **kwargs)
    other = plan_path((0.0, 0.0, 0.0), (40.0, 20.0, math.pi / 2), seed=4, **kwargs)
    assert np.array_equal(first.states, again.states) and first.length == again.length
    # and in a fresh process (where this plan is the first, not the third)
    code = ("import math, sys; from harness.motion import plan_path; "
            f"p = plan_path((0.0, 0.0, 0.0), (40.0, 20.0, math.pi / 2), seed=3, **{kwargs!r}); "
            "sys.stdout.write(p.states.tobytes().hex())")
    fresh = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           cwd=tmp_path, env=environment(tmp_path), timeout=120)
    assert fresh.returncode == 0, fresh.stderr
    assert fresh.stdout == first.states.tobytes().hex()
    assert not (first.states.shape == other.states.shape
                and np.array_equal(first.states, other.states))


def test_planned_polyline_projects_as_the_polyline():
    plan = plan_path((0.0, 0.0, 0.0), (10.0, 35.0, 2.5), turning_radius=3.0)
    planned, plain = plan.reference_path(), polyline_path(plan.points)
    assert isinstance(planned, PlannedPolyline)
    rng = np.random.default_rng(0)
    for x, y in rng.uniform(-10.0, 40.0, size=(300, 2)):
        near = float(rng.uniform(0.0, plain.length))
        for args in ((None, None), (near, 6.0)):
            a, b = planned.project(x, y, *args), plain.project(x, y, *args)
            assert (a.s, a.x, a.y, a.cross_track) == pytest.approx((b.s, b.x, b.y, b.cross_track),
                                                                   abs=1e-12)
    # and it carries the arcs' curvature, where the polyline has 0
    assert planned.max_curvature() == pytest.approx(1.0 / 3.0, rel=1e-6)
    assert plain.max_curvature() == 0.0


PLAN = """\
[scenario]
name = "{name}"
duration = 20.0
step = 0.1

[forcing]
omega = 1.0
vnet = 0.2

[heading]
law = "pd"
torque_limit = 0.1

[plan]
start = [0.0, 0.0, 0.0]
goal = {goal}
obstacles = {obstacles}
clearance = 2.0
turning_radius = 4.0
iterations = {iterations}
"""


def _no_outputs(done, tmp_path):
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()
    return lines[0]


def test_goal_inside_an_obstacle_is_one_line_exit_2_nothing_written(tmp_path):
    toml = tmp_path / "inside.toml"
    toml.write_text(PLAN.format(name="inside", goal="[20.0, 11.0, 0.0]",
                                obstacles="[[20.0, 10.0, 4.0]]", iterations=100))
    line = _no_outputs(sleigh("run", str(toml), "--out", str(tmp_path / "out"),
                              cwd=tmp_path, env=environment(tmp_path)), tmp_path)
    assert line.endswith("inside.toml: plan.goal: (20, 11) is within the clearance 2 m of "
                         "obstacle 0 (20, 10, r = 4): infeasible")


def test_no_path_within_the_budget_is_one_line_exit_2_nothing_written(tmp_path):
    # the goal is walled in by a ring of discs (gaps narrower than twice the clearance)
    ring = [[30.0 + 9.0 * math.cos(k * math.pi / 8), 9.0 * math.sin(k * math.pi / 8), 2.5]
            for k in range(16)]
    toml = tmp_path / "walled.toml"
    toml.write_text(PLAN.format(name="walled", goal="[30.0, 0.0, 0.0]", obstacles=repr(ring),
                                iterations=60))
    line = _no_outputs(sleigh("run", str(toml), "--out", str(tmp_path / "out"),
                              cwd=tmp_path, env=environment(tmp_path)), tmp_path)
    assert "walled.toml: no path from start to goal in 60 iterations (RRT* over Dubins " \
           "curves of radius 4 m, clearance 2 m" in line


@pytest.mark.parametrize("edit,message", [
    ('obstacles = [[20.0, 10.0, 4.0]]', "plan.obstacles: entry 0: the radius must be > 0 m"),
    ('planner = "prm"', "plan.planner: unknown planner 'prm': use one of dubins, rrtstar"),
    ("seed = 0", "plan.seed: must be >= 1, got 0"),
    ("goal = [1.0, 2.0]", "plan.goal: must be [x, y, heading] (m, m, rad)"),
    ("time_limit = -1.0", "plan.time_limit: must be > 0"),
    ("bogus = 1", "plan.bogus: unknown key"),
])
def test_bad_plan_keys_are_one_line_naming_the_key(tmp_path, edit, message):
    text = PLAN.format(name="bad", goal="[40.0, 20.0, 1.5]", obstacles="[[20.0, 10.0, 4.0]]",
                       iterations=10)
    if edit.startswith("obstacles"):
        text = text.replace("[[20.0, 10.0, 4.0]]", "[[20.0, 10.0, 0.0]]")
    else:
        key = edit.split(" = ")[0]
        lines = [line for line in text.splitlines() if not line.startswith(key + " =")]
        text = "\n".join(lines) + "\n" + edit + "\n"
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    assert message in str(caught.value) and "\n" not in str(caught.value)


@pytest.fixture(scope="module")
def around_obstacle():
    from harness.scenarios import prepare, run_scenario

    scenario = load_scenario(ROOT / "scenarios" / "around-obstacle.toml")
    setup = prepare(scenario)
    return setup, run_scenario(scenario, setup)


def _trailing_mean(time, values, period):
    """(1/T) int_{t-T}^t values dt by the trapezoid rule on the samples (NaN for t < T)."""
    integral = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(time) * (values[1:] + values[:-1]))])
    shifted = np.interp(time - period, time, integral)
    mean = (integral - shifted) / period
    mean[time < period] = np.nan
    return mean


def test_around_obstacle_reaches_the_goal_clear_of_the_disc(around_obstacle):
    setup, result = around_obstacle
    scenario, metrics, s = result.scenario, result.metrics, result.signals
    assert compare_result(result).passed
    (cx, cy, r), = scenario.plan.obstacles
    # the actual centre of mass never comes nearer the disc's edge than min_clearance >= 0
    edge = np.hypot(s["x"] - cx, s["y"] - cy) - r
    assert metrics["min_clearance"] == pytest.approx(float(np.min(edge)), abs=1e-12)
    assert metrics["min_clearance"] > 0.0
    # the plan kept its clearance, every centimetre
    assert _dense_clearance(setup.plan, scenario.plan.obstacles) >= scenario.plan.clearance
    assert metrics["path_length"] == setup.plan.length
    # arrival and goal error from trailing means computed here (trapezoid on the samples)
    t, period = result.run.time, scenario.period
    gx, gy, gheading = scenario.plan.goal
    distance = np.hypot(_trailing_mean(t, s["x"], period) - gx,
                        _trailing_mean(t, s["y"], period) - gy)
    arrived = t[np.nonzero(distance <= scenario.heading.acceptance_radius)[0][0]]
    assert metrics["arrival_time"] == pytest.approx(arrived, abs=0.2)
    assert metrics["goal_error"] == pytest.approx(np.nanmin(distance), abs=2e-3)
    assert metrics["goal_error"] < scenario.heading.acceptance_radius
    assert abs(metrics["goal_heading_error"]) < 0.3


def test_turning_radius_below_the_torque_limits_minimum_is_refused(tmp_path):
    toml = tmp_path / "tight.toml"
    toml.write_text(PLAN.format(name="tight", goal="[40.0, 20.0, 1.5]",
                                obstacles="[[20.0, 10.0, 4.0]]", iterations=10)
                    .replace("turning_radius = 4.0", "turning_radius = 1.0"))
    line = _no_outputs(sleigh("run", str(toml), "--out", str(tmp_path / "out"),
                              cwd=tmp_path, env=environment(tmp_path)), tmp_path)
    assert "tight.toml: plan.turning_radius: 1.0 m is below the minimum " in line
    minimum = float(line.split("below the minimum ")[1].split(" m")[0])
    # the period-mean radius at T_b = 0.1 N m (tests/test_turning.py holds the orbits against
    # an independent shooting): between 1 m and the 2.9 m at T_b = 0.025 N m
    assert 1.0 < minimum < 2.9
    assert "heading.torque_limit = 0.1 N m allows at A = -1.14033 N m" in line


def test_no_path_within_the_time_limit_is_one_line_exit_2_nothing_written(tmp_path):
    # the walled-in goal again, with an iteration budget no 0.5 s search reaches: the time
    # limit is what ends the search, and the message says so
    ring = [[30.0 + 9.0 * math.cos(k * math.pi / 8), 9.0 * math.sin(k * math.pi / 8), 2.5]
            for k in range(16)]
    toml = tmp_path / "walled.toml"
    toml.write_text(PLAN.format(name="walled", goal="[30.0, 0.0, 0.0]", obstacles=repr(ring),
                                iterations=1_000_000) + "time_limit = 0.5\n")
    began = time.monotonic()
    line = _no_outputs(sleigh("run", str(toml), "--out", str(tmp_path / "out"),
                              cwd=tmp_path, env=environment(tmp_path)), tmp_path)
    assert "walled.toml: no path from start to goal within the time limit 0.5 s (RRT* over " \
           "Dubins curves of radius 4 m, clearance 2 m" in line
    assert time.monotonic() - began < 60.0


def test_a_blocked_dubins_curve_is_one_line_exit_2_nothing_written(tmp_path):
    toml = tmp_path / "blocked.toml"
    toml.write_text(PLAN.format(name="blocked", goal="[40.0, 0.0, 0.0]",
                                obstacles="[[20.0, 0.0, 4.0]]", iterations=10)
                    + 'planner = "dubins"\n')
    line = _no_outputs(sleigh("run", str(toml), "--out", str(tmp_path / "out"),
                              cwd=tmp_path, env=environment(tmp_path)), tmp_path)
    assert "blocked.toml: the Dubins curve from start to goal (radius 4 m) passes within the " \
           'clearance 2 m of an obstacle or leaves the planning box: use planner = "rrtstar"' in line
