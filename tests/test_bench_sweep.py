"""`sleigh bench --sweep`: the whole grid by the harness's sweep against the C floor of the
shooting (harness/bench/c/shooting_floor.c over the FMU's own sources), per point."""
from __future__ import annotations

import json
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from harness.bench.sweep import FLOOR_COLUMNS, ShootingFloor
from helpers.shooting import scipy_limit_cycle, scipy_monodromy

ROOT = Path(__file__).resolve().parents[1]
SLEIGH = [sys.executable, "-m", "harness"]
COLUMN = {name: k for k, name in enumerate(FLOOR_COLUMNS)}


@pytest.fixture(scope="module")
def floor(fmu_path):
    with ShootingFloor(fmu_path) as compiled:
        yield compiled


@pytest.mark.parametrize("mode", ["rest", "warm"])
def test_floor_cycles_match_an_independent_scipy_shooting(floor, mode):
    """(u, w) of the cycle at phase 0, u0 and |v_net| against scipy DOP853 (rtol 1e-12)
    shooting, to 1e-8 relative, and the largest |Floquet multiplier| against the scipy
    period map's central differences; "warm" starts each point from the previous one's."""
    points = [(10.0, 1.0), (20.0, 5.0), (40.0, 0.5)]
    rows = floor.run(points, row_length=len(points), mode=mode).rows
    for (amplitude, omega), row in zip(points, rows):
        truth = scipy_limit_cycle(amplitude, omega)
        x = np.array(truth["initial_state"])
        assert row[COLUMN["converged"]] == 1.0
        scale = np.max(np.abs(x))
        assert np.max(np.abs(row[[COLUMN["u"], COLUMN["w"]]] - x)) <= 1e-8 * scale, (amplitude, omega)
        assert abs(row[COLUMN["u0"]] - truth["u0"]) <= 1e-8 * abs(truth["u0"])
        assert abs(row[COLUMN["vnet"]] - truth["vnet"]) <= 1e-8 * abs(truth["vnet"])
        # the monodromy from the variational equations: its largest |multiplier|
        largest = np.max(np.abs(np.linalg.eigvals(scipy_monodromy(amplitude, omega, x))))
        assert abs(row[COLUMN["max_multiplier"]] - largest) <= 1e-5, (amplitude, omega)
        assert row[COLUMN["max_multiplier"]] <= 1.0 + 1e-6


def test_floor_period_counts_are_what_the_algorithm_implies(floor):
    """From rest: 4 transient periods + >= 1 Newton period (6-state, P and M at once) + 1
    sampled period, a median <= 12 (issue 20: 11); warm neighbours skip the transient, so
    fewer; A = 0 is the rest point at no cost; every period costs RHS evaluations."""
    amplitudes, omegas = np.linspace(0.0, 40.0, 5), np.linspace(0.5, 20.0, 8)
    points = [(a, w) for a in amplitudes for w in omegas]
    rest = floor.run(points, len(omegas), "rest")
    warm = floor.run(points, len(omegas), "warm")
    forced = np.array([a != 0.0 for a, _ in points])
    for run in (rest, warm):
        rows = run.rows
        assert np.all(rows[:, COLUMN["converged"]] == 1.0)
        assert np.all(rows[~forced, COLUMN["periods"]] == 0)
        assert np.all(rows[~forced, COLUMN["rhs_evaluations"]] == 0)
        assert np.all(rows[forced, COLUMN["rhs_evaluations"]] > 6 * rows[forced, COLUMN["periods"]])
    periods_rest = rest.rows[forced, COLUMN["periods"]]
    assert np.all(periods_rest >= 6)
    assert statistics.median(periods_rest) <= 12
    periods_warm = warm.rows[forced, COLUMN["periods"]]
    assert np.all(periods_warm >= 2)  # one Newton period at least, and the sampled one
    assert statistics.median(periods_warm) < statistics.median(periods_rest)
    assert rest.median_periods == statistics.median(rest.rows[:, COLUMN["periods"]])
    # both starts find the same cycles (to the residual 1e-10 over 1 - |multiplier|)
    x_rest, x_warm = rest.rows[forced][:, 1:3], warm.rows[forced][:, 1:3]
    assert np.all(np.max(np.abs(x_rest - x_warm), axis=1)
                  <= 1e-7 * np.max(np.abs(x_rest), axis=1))


def _bench(*extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([*SLEIGH, "bench", "--sweep", "--sweep-amplitude", "20,40",
                           "--sweep-omega", "2,10", "--sweep-repeats", "2", *extra],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)


def test_bench_sweep_prints_the_rows_side_by_side():
    done = _bench()
    assert done.returncode == 0, done.stderr
    text = done.stdout
    assert "A = 20:40:2, Omega = 2:10:2 (4 points), median of 2 interleaved runs" in text
    for label in ("harness run_sweep, 1 worker", "harness run_sweep, 2 workers",
                  "C floor, from rest", "C floor, warm neighbour",
                  "ratio harness 1 worker / best floor", "harness median periods a point",
                  "2-worker efficiency t1 / (2 t2)", "the C floor in 2 processes (control)"):
        assert label in text, label
    assert "turn scenario" not in text  # --sweep measures the sweep alone


def test_bench_sweep_json_keys_and_agreement():
    done = _bench("--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)["sweep_floor"]
    assert result["points"] == 4 and result["repeats"] == 2
    assert [row["workers"] for row in result["harness"]] == [1, 2]
    for row in result["harness"]:
        assert len(row["samples_s"]) == 2 and row["ms"] > 0 and row["failed"] == 0
        assert row["rhs_evaluations"] is None and row["median_periods"] >= 6
    assert set(result["floor"]) == {"rest", "warm"}
    for row in result["floor"].values():
        assert len(row["samples_ms"]) == 2 and row["converged"] == 4
        assert row["median_rhs_evaluations"] > 0 and row["median_periods"] >= 2
        assert row["ratio"] == pytest.approx(result["harness"][0]["ms"] / row["ms"])
    t1, t2 = (row["wall_s"] for row in result["harness"])
    assert result["efficiency"] == pytest.approx(t1 / (2 * t2))
    # the machine's own 2-process efficiency: the floor over the two amplitude rows at once
    assert 0.0 < result["floor_pair_efficiency"] < 2.0
    assert result["identical_csv"] is True and result["converged_mismatch"] == 0
    # the harness's CSV and the floor: two algorithms, the same FMU model and tolerances
    assert result["max_abs_u0_difference"] < 1e-8
    assert result["max_abs_vnet_difference"] < 1e-8


def test_bench_sweep_refuses_a_single_run_and_bad_grids():
    for extra, message in ((["--sweep-repeats", "1"], "--sweep-repeats: '1'"),
                           (["--sweep-omega", "0:1:3"], "omega must be > 0"),
                           (["--no-sweep"], "--sweep (the sweep alone) and --no-sweep")):
        done = subprocess.run([*SLEIGH, "bench", "--sweep", *extra], capture_output=True,
                              text=True, cwd=ROOT, timeout=60)
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], lines
