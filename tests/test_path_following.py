"""Path following (issue 19): the shipped scenarios circle and figure-eight against their
regression references, the circle's cross-track error against exact geometry, the curvature
feedforward's effect on the steady error, and amplitude scheduling along a path."""
from __future__ import annotations

import math

import numpy as np
import pytest

from harness.regression.scenarios import compare_result
from harness.scenarios.run import feedforward_amplitude, run_scenario
from harness.scenarios.spec import load_scenario
from helpers.paths import ROOT

SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    cache: dict = {}
    folder = tmp_path_factory.mktemp("cache")

    def get(name: str, text: str | None = None):
        if name not in cache:
            with pytest.MonkeyPatch.context() as patch:
                patch.setenv("SLEIGH_CACHE", str(folder))
                if text is None:
                    cache[name] = run_scenario(load_scenario(SCENARIOS / f"{name}.toml"))
                else:
                    path = folder / f"{name}.toml"
                    path.write_text(text)
                    cache[name] = run_scenario(load_scenario(path))
        return cache[name]

    return get


@pytest.mark.parametrize("name", ["circle", "figure-eight"])
def test_path_scenarios_match_their_references(results, name):
    comparison = compare_result(results(name))
    assert comparison.passed, "\n".join(comparison.messages())


def _steady(result, seconds: float) -> np.ndarray:
    time = result.run.time
    return result.signals["cross_track"][time >= time[-1] - seconds]


def test_circle_cross_track_is_the_exact_distance_and_the_metrics_its_statistics(results):
    result = results("circle")
    s, time = result.signals, result.run.time
    distance = np.hypot(s["x_mean"], s["y_mean"] - 15.0)
    np.testing.assert_allclose(s["cross_track"], 15.0 - distance, rtol=0, atol=1e-9)  # left = inside
    np.testing.assert_allclose(np.hypot(s["path_x"], s["path_y"] - 15.0), 15.0, rtol=1e-12)
    # the metrics: over t >= T, RMS time-weighted by the trapezoid rule
    after = time >= 2 * math.pi
    t, e = time[after], s["cross_track"][after]
    rms = math.sqrt(np.sum(np.diff(t) * (e[1:] ** 2 + e[:-1] ** 2) / 2) / (t[-1] - t[0]))
    assert result.metrics["cross_track_rms"] == pytest.approx(rms, rel=1e-12)
    assert result.metrics["cross_track_max"] == np.max(np.abs(e))
    assert np.max(np.abs(s["torque"] - s["feedforward_torque"])) <= 0.1 + 1e-12   # torque_limit


def test_curvature_feedforward_removes_the_steady_cross_track_error(results):
    """Last 60 s of the 240 s circle: with the feedforward (bias, yaw rate and crab angle of
    the turning orbit) the error is below the issue's 0.05 m and still falling (0.0005 m
    at 300-600 s of a 600 s run); the LOS + PD law alone settles ~0.13 m inside."""
    with_feedforward = _steady(results("circle"), 60.0)
    text = (SCENARIOS / "circle.toml").read_text()
    text = text.replace("curvature_feedforward = true", "curvature_feedforward = false")
    text = text.replace('name = "circle"', 'name = "circle-feedback-only"')
    text = text[:text.index("[regression]")]
    without = _steady(results("circle-feedback-only", text), 60.0)
    rms_with = math.sqrt(np.mean(with_feedforward ** 2))
    rms_without = math.sqrt(np.mean(without ** 2))
    print(f"steady cross_track_rms: {rms_with:.4g} m with, {rms_without:.4g} m without")
    assert rms_with <= 0.05
    assert rms_without > 0.1
    assert rms_with < rms_without / 10


def test_figure_eight_goes_round_both_lobes(results):
    result = results("figure-eight")
    s = result.signals
    path = result.scenario.reference_path.path
    assert result.metrics["cross_track_max"] < 7.0   # the start from rest swings the sleigh
    steady = _steady(result, 200.0)
    assert math.sqrt(np.mean(steady ** 2)) < 0.2
    # both lobes visited: the mean path reaches the top (y = 24) and the bottom (y = 0)
    assert np.max(s["y_mean"]) > 23.0 and path.length > 70.0
    turned = s["theta_mean"][-1] - s["theta_mean"][0]
    assert abs(turned) < math.pi   # a figure eight turns both ways


SCHEDULED = """\
[scenario]
name = "scheduled"
duration = 120.0

[forcing]
vnet = 0.2

[heading]
law = "pd"
torque_limit = 0.1

[path]
type = "polyline"
points = [[0.0, 0.0], [8.0, 0.0], [60.0, 0.0]]
lookahead = 3.0
speed = [0.2, 0.35]
"""


def test_amplitude_scheduling_follows_the_segment_speeds(results):
    result = results("scheduled", SCHEDULED)
    s, time = result.signals, result.run.time
    scenario = result.scenario
    slow, fast = (feedforward_amplitude(scenario, v) for v in (0.2, 0.35))
    amplitude = s["amplitude"]
    assert set(np.unique(amplitude)) == {slow, fast}
    switch = time[np.flatnonzero(amplitude == fast)[0]]
    period = 2 * math.pi
    assert switch / period == pytest.approx(round(switch / period), abs=1e-9)   # at a kT
    # the switch follows the first period boundary after the mean position passes x = 8 m
    passed = time[np.flatnonzero(s["x_mean"] >= 8.0)[0]]
    assert passed <= switch <= passed + period + 0.05
    # and the speed follows: v_net over the last period near 0.35 m/s
    assert result.metrics["vnet_final"] == pytest.approx(0.35, rel=0.05)
    assert result.metrics["amplitude_final"] == fast
