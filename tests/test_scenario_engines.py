"""``sleigh run --engine native|python``: the plant and the controller FMU's C core on the
native master in one C call, or the harness's loop calling the same core each step.

Every shipped scenario whose laws are built in gives the same run on both engines (the
period-mean heading to 1e-9 rad over the whole run, the waypoint times exactly, every metric);
the native engine is the default there; a scenario with a Python part ([path], [plan],
``module:Class``) or an FMI 3.0 plant runs on the Python engine, and asking for ``native``
there is one line and exit 2.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from harness.fmu.plant import open_plant
from harness.scenarios.run import choose_scenario_engine, prepare, run_scenario
from harness.scenarios.spec import load_scenario
from helpers.paths import ROOT
from helpers.processes import sleigh

SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
BUILT_IN = [p for p in SCENARIOS
            if (s := load_scenario(p)).reference_path is None and s.plan is None]
FMU3 = ROOT / "dist" / "ChaplyginSleigh-fmi3.fmu"


@pytest.mark.parametrize("path", BUILT_IN, ids=lambda p: p.stem)
def test_both_engines_give_the_same_run(path):
    scenario = load_scenario(path)
    setup = prepare(scenario)
    with open_plant(scenario.fmu, parameters=scenario.plant) as plant:
        assert choose_scenario_engine(setup, None, plant) == "native"
    native = run_scenario(scenario, setup, engine="native")
    python = run_scenario(scenario, setup, engine="python")
    difference = np.max(np.abs(native.signals["theta_mean"] - python.signals["theta_mean"]))
    assert difference <= 1e-9, difference
    assert native.metrics["waypoint_times"] == python.metrics["waypoint_times"]
    if scenario.heading.waypoints:
        assert len(native.metrics["waypoint_times"]) == len(scenario.heading.waypoints)
    for key, value in python.metrics.items():
        if isinstance(value, float):
            assert native.metrics[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
        else:
            assert native.metrics[key] == value, key
    for name in ("x", "y", "torque", "torque_rate", "torque_accel", "heading_torque"):
        np.testing.assert_allclose(native.signals[name], python.signals[name], rtol=0, atol=1e-9)


def test_python_parts_and_fmi3_plants_run_on_python_and_native_is_refused(tmp_path):
    circle = ROOT / "scenarios" / "circle.toml"
    done = sleigh("run", str(circle), "--engine", "native", "--out", str(tmp_path / "a"),
                  cwd=tmp_path)
    assert done.returncode == 2
    line, = done.stderr.strip().splitlines()
    assert "path follower runs in Python" in line and "--engine python" in line
    assert not (tmp_path / "a" / "circle.csv").exists()
    pd_turn = ROOT / "scenarios" / "pd-turn.toml"
    done = sleigh("run", str(pd_turn), "--fmu", str(FMU3), "--engine", "native", "--out",
                  str(tmp_path / "b"), cwd=tmp_path)
    assert done.returncode == 2 and "FMI 2.0 plant" in done.stderr, done.stderr
    done = sleigh("run", str(pd_turn), "--fmu", str(FMU3), "--out", str(tmp_path / "c"),
                  "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["name"] == "pd-turn"
