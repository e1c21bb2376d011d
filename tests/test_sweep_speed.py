"""Issue 13, the sweep part: the cheaper shooting gives today's results on the whole Fig. 9
grid (u0, v_net within 1e-9 of the values of main before the change, in
tests/helpers/data/fig9_shooting_main.csv), integrates fewer periods, and the C shooting
loop of `sleigh bench` runs the same algorithm (same results, same periods)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from harness.analysis import limit_cycle
from harness.bench.sweep import fig9_points, shooting_against_c, sweep_speed_table
from helpers import fig9_shooting

REFERENCE = Path(__file__).parent / "helpers" / "data" / "fig9_shooting_main.csv"


@pytest.fixture(scope="module")
def fig9_rows(fmu_path):
    return fig9_shooting.shoot(fig9_shooting.fig9_grid(), fmu_path)


@pytest.fixture(scope="module")
def plant(fmu_path):
    from harness.fmu.plant import open_plant

    with open_plant(fmu_path) as own:
        yield own


def test_fig9_grid_results_unchanged_against_main(fig9_rows):
    reference = fig9_shooting.read(REFERENCE)
    differences = fig9_shooting.max_differences(fig9_rows, reference)
    assert differences["converged_mismatch"] == 0
    for key in ("u0", "vnet", "vnet_signed"):
        assert differences[key] <= 1e-9, (key, differences)
    # The multipliers: the FMU's variational monodromy, within 1e-7 of the central one.
    assert differences["max_multiplier"] <= 1e-7, differences


def test_fig9_grid_integrates_fewer_periods_than_main(fig9_rows):
    differences = fig9_shooting.max_differences(fig9_rows, fig9_shooting.read(REFERENCE))
    assert differences["reference_periods_mean"] > 32.0  # main: 32.7 periods per point
    assert differences["periods_mean"] < 24.0            # 22.8 with finite differences


def test_the_multipliers_monodromy_is_the_central_difference_of_the_period_map(plant):
    """The cycle's monodromy (the FMU's variational one, from the fixed point's own period
    map) is the one a fresh central difference of the FMU's period map gives (1e-7)."""
    cycle = limit_cycle.find_limit_cycle(20.0, 1.0, plant=plant, with_hb_error=False)
    period_map = limit_cycle._PeriodMap(plant, 20.0, 1.0)

    fresh = period_map.monodromy(np.array(cycle.initial_state))
    assert np.max(np.abs(fresh - np.array(cycle.monodromy))) < 1e-7


def test_c_shooting_loop_runs_the_same_algorithm(fmu_path):
    result = shooting_against_c(fmu_path, fig9_points((5, 4)), repeats=1)
    assert result["converged_mismatch"] == 0
    assert result["max_abs_u0_difference"] < 1e-10
    assert result["max_abs_vnet_difference"] < 1e-10
    assert abs(result["harness_periods_per_point"] - result["c_periods_per_point"]) < 1.0
    assert result["harness_ms"] > 0 and result["c_ms"] > 0
    assert result["ratio"] == result["harness_ms"] / result["c_ms"]
    text = "\n".join(sweep_speed_table(result))
    assert "ratio harness / C (target <= 2)" in text and "load average" in text


def test_bench_scaling_below_the_smallest_sweep_is_refused(tmp_path):
    done = subprocess.run([sys.executable, "-m", "harness", "bench", "--scaling", "10"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "below the smallest sweep" in done.stderr


def test_scaling_and_dask_benchmarks_run_and_their_table_shows_every_measure(fmu_path):
    """Small sizes (the bench runs 1k..100k points): each sweep in a fresh process, the Dask
    runs on a real scheduler and 2 workers, their CSVs byte-identical to the local one."""
    from harness.bench.sweep import dask_efficiency, sweep_scaling

    scaling = sweep_scaling((100, 200), fmu_path=fmu_path)
    assert [run["points"] for run in scaling["runs"]] == [100, 200]
    assert all(run["failed"] == 0 and run["peak_rss_mb"] > 0 for run in scaling["runs"])
    dask = dask_efficiency(200, fmu_path=fmu_path)
    assert dask["identical_rows"] is True
    assert 0 < dask["efficiency"] and 0 < dask["efficiency_warm"]
    text = "\n".join(sweep_speed_table(None, scaling, dask))
    for needle in ("100 points", "200 points", "first sweep on the new cluster",
                   "second sweep (workers warm)", "target >= 80%", "CSVs identical"):
        assert needle in text, text
