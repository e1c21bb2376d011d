"""The turning orbits under A sin(Omega t) + T_b (issue 19): ``sleigh turning`` against an
independent scipy shooting, the inverse (radius or yaw rate -> T_b), bad input, and the
cached map over (A, T_b) against direct shooting off its nodes."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from harness.fmu.plant import open_plant
from harness.motion import averaged_model, turning_orbit
from helpers.paths import FMU_PATH
from helpers.processes import environment, sleigh
from helpers.shooting import scipy_turning_orbit


def _turning(tmp_path, *args: str):
    return sleigh("turning", "--fmu", str(FMU_PATH), *args, "--json", cwd=tmp_path,
                  env=environment(tmp_path))


@pytest.mark.parametrize("amplitude, bias", [(0.8, 0.02), (-1.1403253331508474, 0.004),
                                             (2.0, -0.1)])
def test_turning_against_independent_scipy_shooting(tmp_path, amplitude, bias):
    done = _turning(tmp_path, "--amplitude", repr(amplitude), "--omega", "1", "--bias", repr(bias))
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout)
    reference = scipy_turning_orbit(amplitude, 1.0, bias)
    assert got["converged"] is True and got["bias"] == bias
    assert abs(got["radius"] / reference["radius"] - 1.0) <= 1e-8
    assert abs(got["yaw_rate_mean"] / reference["yaw_rate_mean"] - 1.0) <= 1e-8
    assert abs(got["vnet"] / reference["vnet"] - 1.0) <= 1e-8
    np.testing.assert_allclose(got["initial_state"], reference["initial_state"], rtol=1e-7)
    # a stable orbit; each period the same rigid motion: |d| = 2 R |sin(dtheta / 2)|
    assert max(math.hypot(re, im) for re, im in got["floquet_multipliers"]) < 1.0
    chord = math.hypot(*got["displacement"])
    assert abs(chord - 2 * got["radius"] * abs(math.sin(got["heading_change"] / 2))) <= 1e-12 * chord
    assert got["yaw_rate_mean"] == pytest.approx(got["heading_change"] / (2 * math.pi), rel=1e-15)
    # the unicycle model: speed = mean radius x |yaw rate|, curvature = sign / mean radius
    assert got["mean_speed"] == pytest.approx(got["mean_radius"] * abs(got["yaw_rate_mean"]), rel=1e-12)
    assert got["curvature"] == pytest.approx(math.copysign(1 / got["mean_radius"], got["yaw_rate_mean"]),
                                             rel=1e-12)


def test_zero_bias_is_the_straight_cycle(tmp_path):
    done = _turning(tmp_path, "--amplitude", "2", "--omega", "1", "--bias", "0")
    got = json.loads(done.stdout)
    assert done.returncode == 0 and got["converged"]
    assert abs(got["yaw_rate_mean"]) < 1e-10 and abs(got["curvature"]) < 1e-10
    assert abs(got["crab_angle"]) < 1e-9


def test_inverse_round_trips(tmp_path):
    done = _turning(tmp_path, "--amplitude", "0.8", "--omega", "1", "--radius", "-15",
                    "--torque-limit", "0.5")
    assert done.returncode == 0, done.stderr
    solved = json.loads(done.stdout)
    assert solved["radius"] == pytest.approx(15.0, rel=1e-9) and solved["yaw_rate_mean"] < 0.0
    reference = scipy_turning_orbit(0.8, 1.0, solved["bias"])
    assert reference["radius"] == pytest.approx(15.0, rel=1e-8)
    done = _turning(tmp_path, "--amplitude", "0.8", "--omega", "1", "--yaw-rate", "0.05")
    assert done.returncode == 0, done.stderr
    by_rate = json.loads(done.stdout)
    assert by_rate["yaw_rate_mean"] == pytest.approx(0.05, rel=1e-9)
    assert abs(by_rate["bias"]) <= 0.8   # the default limit |A|


@pytest.mark.parametrize("args, words", [
    (["--radius", "0.5", "--torque-limit", "0.05"],
     "no bias within the torque limit 0.05 N m reaches radius = 0.5 m"),
    (["--radius", "0"], "radius must not be 0 m"),
    (["--yaw-rate", "0"], "yaw_rate must not be 0 rad/s"),
    ([], "give one of --bias, --radius and --yaw-rate"),
    (["--bias", "nan"], "argument --bias: 'nan'"),
    (["--bias", "1", "--radius", "3"], "not allowed with argument"),
    (["--radius", "3", "--torque-limit", "-1"], "argument --torque-limit: '-1'"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, words):
    done = _turning(tmp_path, "--amplitude", "0.8", "--omega", "1", *args)
    lines = done.stderr.splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert lines[0].startswith("sleigh turning: error: ") and words in lines[0], lines[0]


#: Off-node points (A [N m], T_b [N m]) of the two maps below.
OFF_NODES_1D = [(-1.1403253331508474, b) for b in (-0.00517, -0.0021, 0.00093, 0.0044)]
OFF_NODES_2D = [(0.73, 0.0037), (0.85, -0.0111), (0.96, 0.0163), (0.81, -0.0018)]


def test_map_against_direct_shooting_and_its_cache(tmp_path, monkeypatch):
    """The interpolated unicycle model against direct shooting at off-node points (the
    measured worst relative errors, (curvature, speed, crab angle, yaw rate, inverse T_b):
    1-D map of a scenario, 17 biases on +-0.006 N m: 6e-9, 3e-9, 2e-8, 4e-9, 5e-7; 2-D map,
    4 amplitudes 0.1 N m apart x 9 biases on +-0.02 N m: 1.5e-3, 1.2e-3, 9.5e-3, 6.8e-4,
    2.1e-3; the bounds are about twice those); the map
    is written once to the cache and read back the same; a damaged cache is recomputed."""
    monkeypatch.setenv("SLEIGH_CACHE", str(tmp_path / "cache"))
    with open_plant(FMU_PATH) as plant:
        for amplitudes, biases, points, bound in (
                ([-1.1403253331508474], np.linspace(-0.006, 0.006, 17), OFF_NODES_1D,
                 (1e-7, 1e-7, 1e-7, 1e-7, 1e-6)),
                ([0.7, 0.8, 0.9, 1.0], np.linspace(-0.02, 0.02, 9), OFF_NODES_2D,
                 (3e-3, 3e-3, 2e-2, 3e-3, 4e-3))):
            model = averaged_model(1.0, amplitudes, biases, plant=plant)
            for amplitude, bias in points:
                direct = turning_orbit(amplitude, 1.0, bias, plant=plant)
                errors = (model.curvature_at(amplitude, bias) / direct.curvature - 1,
                          model.speed_at(amplitude, bias) / direct.mean_speed - 1,
                          model.crab_angle_at(amplitude, bias) / direct.crab_angle - 1,
                          model.yaw_rate_at(amplitude, bias) / direct.yaw_rate_mean - 1,
                          model.bias_for_curvature(amplitude, direct.curvature) / bias - 1)
                print(len(amplitudes), amplitude, bias, ["%.2e" % e for e in errors])
                assert all(abs(e) <= b for e, b in zip(errors, bound)), errors
        files = list((tmp_path / "cache").glob("averaged-model-*.npz"))
        assert len(files) == 2
        again = averaged_model(1.0, amplitudes, biases, plant=plant)
        np.testing.assert_array_equal(again.curvature, model.curvature)
        np.testing.assert_array_equal(again.crab_angle, model.crab_angle)
        for file in files:
            file.write_bytes(b"not a numpy archive")
        rebuilt = averaged_model(1.0, amplitudes, biases, plant=plant)
    np.testing.assert_array_equal(rebuilt.curvature, model.curvature)


def test_fmi3_plant_holds_the_bias_exactly(tmp_path):
    """FMI 3.0 has no input derivatives, but a constant bias needs none: the same orbit."""
    from helpers.paths import FMU3_PATH

    args = ("--amplitude", "0.8", "--omega", "1", "--bias", "0.02", "--json")
    fmi2 = json.loads(_turning(tmp_path, *args[:-1]).stdout)
    done = sleigh("turning", "--fmu", str(FMU3_PATH), *args, cwd=tmp_path, env=environment(tmp_path))
    assert done.returncode == 0, done.stderr
    fmi3 = json.loads(done.stdout)
    assert fmi3["radius"] == pytest.approx(fmi2["radius"], rel=1e-12)
    assert fmi3["yaw_rate_mean"] == pytest.approx(fmi2["yaw_rate_mean"], rel=1e-12)


def test_the_averaged_models_lookups_are_its_spline_and_numpys_interp():
    """A one-amplitude map's lookups, evaluated in plain floats, are the not-a-knot cubic over
    the biases (harness.motion.splines, evaluated by numpy) bit for bit and scipy's
    CubicSpline to rounding, and the inverse table is numpy's interp bit for bit: at the
    nodes, between them and beyond the ends (the end pieces extended, the inverse held)."""
    from scipy.interpolate import CubicSpline

    from harness.motion import AveragedModel
    from harness.motion.splines import cubic_spline

    biases = np.linspace(-0.006, 0.006, 17)
    speed = 0.2 + 3.0 * biases ** 2 + 0.01 * np.sin(300.0 * biases)
    yaw_rate = 1.7 * biases + 40.0 * biases ** 3
    crab = 0.05 * np.cos(200.0 * biases)
    model = AveragedModel(1.0, np.array([-1.14]), biases, speed[None, :], yaw_rate[None, :],
                          (yaw_rate / speed)[None, :], crab[None, :])
    rng = np.random.default_rng(3)
    points = np.concatenate([biases, rng.uniform(-0.008, 0.008, 2000), [-0.0061, 0.0061]])
    for table, lookup in ((speed, model.speed_at), (yaw_rate, model.yaw_rate_at),
                          (crab, model.crab_angle_at)):
        got = np.array([lookup(-1.14, b) for b in points.tolist()])
        np.testing.assert_array_equal(got, cubic_spline(biases, table)(points))
        np.testing.assert_allclose(got, CubicSpline(biases, table)(points), rtol=0,
                                   atol=1e-13 * np.max(np.abs(table)))
    fine = np.linspace(biases[0], biases[-1], 16 * 16 + 1)
    values = cubic_spline(biases, yaw_rate)(fine) / cubic_spline(biases, speed)(fine)
    curvatures = np.concatenate([values, rng.uniform(values[0] * 1.2, values[-1] * 1.2, 2000)])
    got = np.array([model.bias_for_curvature(-1.14, k) for k in curvatures.tolist()])
    np.testing.assert_array_equal(got, np.interp(curvatures, values, fine))


_SOLVE = """
import json, sys
from harness.fmu.plant import open_plant
from harness.motion import solve_bias
with open_plant(sys.argv[1]) as plant:
    orbit = solve_bias(-1.1403253331508474, 1.0, radius=-10.0, torque_limit=0.1, plant=plant)
print(json.dumps({"bias": orbit.bias.hex(), "mean_radius": orbit.mean_radius.hex(),
                  "crab_angle": orbit.crab_angle.hex(), "radius": orbit.radius,
                  "searched": "scipy.optimize" in sys.modules}))
"""


def test_a_solved_bias_is_kept_in_the_cache_and_its_orbit_is_the_same(tmp_path):
    """solve_bias writes its root to the cache; the next process shoots that orbit once,
    without the search (scipy.optimize is not imported), and gets the same orbit bit for
    bit; a damaged cache file is searched again."""
    import subprocess
    import sys

    env = environment(tmp_path, SLEIGH_CACHE=str(tmp_path / "cache"))

    def solve() -> dict:
        done = subprocess.run([sys.executable, "-c", _SOLVE, str(FMU_PATH)], env=env, text=True,
                              capture_output=True, timeout=120)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)

    first = solve()
    assert first["searched"] and first["radius"] == pytest.approx(10.0, rel=1e-9)
    files = list((tmp_path / "cache").glob("solve-bias-*.json"))
    assert len(files) == 1
    second = solve()
    assert not second["searched"]
    assert {**second, "searched": True} == first
    files[0].write_text("{not json")
    third = solve()
    assert third == first
