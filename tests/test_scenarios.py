"""Scenario files (issue 10): the shipped scenarios' metrics against independent truth.

* paper-turn equals `sleigh turn` (the paper's integral law, settling 76.5 s);
* the PD turn and the square's waypoint run against the independent scipy sampled-data
  loop of helpers.sampled_loop (written from the issue's definitions): settling and
  waypoint times to 0.5 s;
* the speed loop brings the mismatched plant's v_net within 2 % of the target (and without
  it, it is not);
* energy: the rotor's work minus the dissipation is the change of the kinetic energy (1);
* every shipped scenario matches its [regression] reference (what `sleigh regression`
  checks in CI).
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from harness.scenarios import load_scenario, run_scenario
from harness.regression.scenarios import compare_result, scenario_files
from harness.simulation.turn import TurnConfig, run_turn

from helpers.paths import ROOT
from helpers.sampled_loop import WaypointLaw, pd_law, run, settling

SCENARIOS = ROOT / "scenarios"
SHIPPED = ("paper-turn", "pd-turn", "square", "mismatch", "mismatch-no-speed-loop", "noise")


@pytest.fixture(scope="module")
def results():
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = run_scenario(load_scenario(SCENARIOS / f"{name}.toml"))
        return cache[name]

    return get


def test_shipped_scenarios_exist_with_references():
    files = {p.stem: p for p in scenario_files(SCENARIOS)}
    assert set(SHIPPED) <= set(files)
    for name in SHIPPED:
        scenario = load_scenario(files[name])
        assert scenario.name == name
        assert scenario.regression is not None and scenario.regression.reference.is_file()


def test_paper_turn_scenario_equals_sleigh_turn(results):
    """The scenario's law is the controller FMU's C core, as in the turn's default, native
    engine: the plant's outputs bit for bit, the metrics equal (settling within 1e-9 s: theta_bar
    is summed by another window); within 1e-12 rad and 1e-9 s of the turn's Python engine
    (harness/control/integral.py, a second implementation of the law)."""
    result = results("paper-turn")
    metrics = result.metrics
    native = run_turn(TurnConfig())
    assert native.engine == "native"
    np.testing.assert_array_equal(result.signals["theta"], native.theta)
    assert np.max(np.abs(result.signals["theta_mean"] - native.theta_mean)) <= 1e-12
    assert abs(metrics["settling_time"] - native.settling_time) <= 1e-9
    assert round(metrics["settling_time"], 1) == 76.5
    assert metrics["heading_final"] == native.heading_final
    assert metrics["vnet_final"] == native.vnet
    assert metrics["peak_heading_torque"] == native.peak_integral_torque
    assert metrics["amplitude"] == native.amplitude
    turn = run_turn(TurnConfig(), engine="python")
    assert np.max(np.abs(result.signals["theta_mean"] - turn.theta_mean)) <= 1e-12
    assert abs(metrics["settling_time"] - turn.settling_time) <= 1e-9


def test_pd_turn_against_independent_scipy_loop(results):
    result = results("pd-turn")
    metrics = result.metrics
    reference = lambda t: 0.0 if t < 150.0 else math.pi / 2  # noqa: E731
    times, theta_bar, _, _, torques = run(metrics["amplitude"], pd_law(0.12, 0.6, 0.03, reference))
    independent = settling(times, theta_bar, 150.0, math.pi / 2, 0.02 * math.pi / 2)
    assert abs(metrics["settling_time"] - independent) <= 0.5
    assert metrics["settling_time"] <= 40.0                  # the goal
    assert metrics["peak_heading_torque"] <= 0.03
    assert np.max(np.abs(result.signals["heading_torque"])) <= 0.03
    # the paper's law takes 76.5 s for the same turn
    assert metrics["settling_time"] < results("paper-turn").metrics["settling_time"] / 2
    assert abs(metrics["heading_final"] - theta_bar[-1]) < 1e-3


def test_square_waypoints_against_independent_scipy_loop(results):
    metrics = results("square").metrics
    law = WaypointLaw(0.12, 0.6, 0.1, [(10, 0), (10, 10), (0, 10), (0, 0)], 1.0)
    run(metrics["amplitude"], law, duration=240.0)
    assert len(law.times) == 4
    assert len(metrics["waypoint_times"]) == 4 and metrics["waypoints_reached"] == 4
    np.testing.assert_allclose(metrics["waypoint_times"], law.times, atol=0.5, rtol=0)
    assert metrics["peak_heading_torque"] <= 0.1
    assert metrics["settling_time"] is None and metrics["overshoot"] is None
    # after the last waypoint, no heading torque
    signals = results("square").signals
    after = results("square").run.time > metrics["waypoint_times"][-1]
    assert np.all(signals["heading_torque"][after] == 0.0)


def test_speed_loop_restores_vnet_of_mismatched_plant(results):
    with_loop = results("mismatch").metrics
    without = results("mismatch-no-speed-loop").metrics
    target = 0.2
    scenario = load_scenario(SCENARIOS / "mismatch.toml")
    assert scenario.plant.alpha == pytest.approx(1.2 * scenario.model.alpha, rel=1e-12)
    assert with_loop["amplitude"] == without["amplitude"]        # the same model feedforward
    assert abs(without["vnet_final"] - target) > 0.1 * target     # the mismatch costs > 10 %
    assert abs(with_loop["vnet_final"] - target) <= 0.02 * target
    assert abs(with_loop["amplitude_final"]) > abs(with_loop["amplitude"])


def test_energy_is_rotor_work_minus_dissipation_plus_kinetic_energy_change(results, tmp_path):
    """The motor's work minus the dissipation is the change of the FMU's kinetic energy (1),
    for FMI 2.0 (Taylor-polynomial torque) and FMI 3.0 (held torque) alike."""
    from helpers.paths import FMU3_PATH

    fmi3 = tmp_path / "fmi3.toml"
    fmi3.write_text((SCENARIOS / "noise.toml").read_text()
                    .replace('name = "noise"', f'name = "fmi3"\nfmu = "{FMU3_PATH}"')
                    .replace("duration = 300.0", "duration = 200.0"))
    runs = [results(name) for name in ("paper-turn", "square", "noise")]
    runs.append(run_scenario(load_scenario(fmi3)))
    assert runs[-1].run.input_derivatives is False
    for result in runs:
        energy = result.signals["kinetic_energy"]
        balance = result.metrics["energy"] - result.metrics["dissipated"] - (energy[-1] - energy[0])
        assert abs(balance) < 1e-6, result.scenario.name
        assert result.metrics["energy"] > 0


def test_noise_is_seeded_and_changes_the_run(results):
    noisy = results("noise")
    again = run_scenario(load_scenario(SCENARIOS / "noise.toml"))
    np.testing.assert_array_equal(noisy.signals["theta"], again.signals["theta"])
    noise = noisy.signals["noise_torque"]
    assert abs(np.std(noise) - 0.02) < 0.002 and abs(np.mean(noise)) < 0.002
    clean = results("pd-turn").signals["theta"]
    assert np.max(np.abs(noisy.signals["theta"] - clean)) > 1e-3
    # The stream is the C generator's (docs/scenarios.md), from the independent reference:
    # draw k at communication point k, held over the step.
    from helpers.noise_reference import normal_draws

    expected = 0.02 * np.array(normal_draws(1, noise.size))
    np.testing.assert_array_equal(noise, expected)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_matches_its_reference(name, results):
    comparison = compare_result(results(name))
    assert comparison.passed, "\n".join(comparison.messages())


def test_sleigh_run_writes_csv_png_json_and_index(tmp_path):
    files = [str(SCENARIOS / "paper-turn.toml"), str(SCENARIOS / "pd-turn.toml")]
    done = subprocess.run([sys.executable, "-m", "harness", "run", *files, "--out",
                           str(tmp_path / "out"), "--json"], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    lines = [json.loads(line) for line in done.stdout.splitlines()]
    assert [m["name"] for m in lines] == ["paper-turn", "pd-turn"]
    for key in ("name", "amplitude", "heading_final", "settling_time", "overshoot",
                "vnet_final", "peak_heading_torque", "waypoint_times", "energy"):
        assert key in lines[0], key
    assert round(lines[0]["settling_time"], 1) == 76.5
    index = (tmp_path / "out" / "index.html").read_text()
    for name in ("paper-turn", "pd-turn"):
        for ext in ("csv", "png", "json"):
            assert (tmp_path / "out" / f"{name}.{ext}").is_file()
            assert f'href="{name}.{ext}"' in index
        assert json.loads((tmp_path / "out" / f"{name}.json").read_text())["name"] == name
    header = (tmp_path / "out" / "pd-turn.csv").read_text().splitlines()[0].split(",")
    for column in ("time", "u", "omega", "theta", "x", "y", "phi", "phi_dot", "theta_mean",
                   "theta_reference", "heading_torque", "feedforward_torque", "torque"):
        assert column in header


def test_custom_controller_law(tmp_path):
    path = tmp_path / "custom.toml"
    path.write_text('[scenario]\nduration = 20.0\n[forcing]\namplitude = -1.1403\n'
                    '[heading]\nlaw = "helpers.custom_laws:ConstantTorque"\n'
                    'options = { value = 0.01 }\ntorque_limit = 0.004\n')
    result = run_scenario(load_scenario(path))
    assert np.all(result.signals["heading_torque"] == 0.004)      # clipped at the limit
    assert result.metrics["peak_heading_torque"] == 0.004


def test_sleigh_regression_checks_the_scenario_files(tmp_path):
    done = subprocess.run([sys.executable, "-m", "harness", "regression", "--scenario",
                           "pd-turn", "--scenarios", str(SCENARIOS), "--json"],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["passed"] and list(result["scenarios"]) == ["pd-turn"]
    # a perturbed copy of the reference fails with the signal named
    copy = tmp_path / "pd-turn.toml"
    copy.write_text((SCENARIOS / "pd-turn.toml").read_text())
    rows = (SCENARIOS / "pd-turn.csv").read_text().splitlines()
    header = rows[0].split(",")
    row = rows[100].split(",")
    column = header.index("theta_mean")
    row[column] = repr(float(row[column]) + 1e-3)
    rows[100] = ",".join(row)
    (tmp_path / "pd-turn.csv").write_text("\n".join(rows) + "\n")
    done = subprocess.run([sys.executable, "-m", "harness", "regression", "--scenario",
                           "pd-turn", "--scenarios", str(tmp_path)],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 1
    assert "FAIL pd-turn: theta_mean left its band at t = 99 s" in done.stderr
