"""The benchmark runs end to end and measures what it says: the FMU closed
loop and the scipy loop it is compared with reach the accuracy claimed
against the tight reference, and every reported time is a positive median."""
from __future__ import annotations

import pytest

from harness.bench import BenchConfig, format_table, run_benchmarks


@pytest.fixture(scope="module")
def benchmarks(fmu_path):
    """One run of the benchmarks (one timed repeat, no sweep) for the tests of this file."""
    return run_benchmarks(BenchConfig(repeats=1, sweep=False, fmu_path=fmu_path))


def test_bench_measures_matched_accuracy_side_by_side(benchmarks):
    result = benchmarks
    turn, step = result["turn"], result["step"]
    # The FMU loop is within the controller's sampling error of the
    # continuous-time loop; the scipy loop was tuned to be at least as good.
    assert turn["fmu_error_rad"] < 1e-6
    assert turn["scipy_error_rad"] <= turn["fmu_error_rad"]
    for value in (turn["fmu_s"], turn["scipy_s"], step["harness_us"], step["plant_us"],
                  step["fmpy_dostep_us"], result["dostep_h001"]["us"]):
        assert value > 0.0
    assert step["ratio"] == step["harness_us"] / step["fmpy_dostep_us"]
    assert "bare fmpy doStep at h = 0.01 s" in format_table(result)


def test_c_turn_loop_agrees_with_the_harness(benchmarks):
    """The C reference loop of the speed comparison computes the same turn (final period-mean
    heading to 1e-12 rad), so its per-step cost is a like-for-like comparison: the bench's own
    ``closed_loop_against_c(fmu_path, TurnConfig().resolved_amplitude(), repeats=1)``."""
    result = benchmarks["closed_loop_vs_c"]
    assert result["theta_mean_difference_rad"] <= 1e-12
    assert result["c_us"] > 0.0 and result["harness_us"] > 0.0
    # The native engine (issue 13) measured in the same interleaved runs, same turn.
    assert result["native_us"] > 0.0 and result["native_master_us"] > 0.0
    assert result["native_ratio"] == result["native_us"] / result["c_us"]
    assert result["native_theta_mean_difference_rad"] <= 1e-12
    from harness.bench.closed_loop import speed_table

    lines = speed_table(result, {"turn_json_s": 0.3, "turn_target_s": 0.4, "help_s": 0.05,
                                 "help_target_s": 0.2})
    assert any(line.startswith("  ratio native engine / C (target <= 3)") for line in lines)
    assert any("native master alone" in line for line in lines)


def test_bench_without_a_c_compiler_stops_before_any_work(tmp_path):
    """The bench compiles its C reference loops (package data, harness/bench/c/) at run
    time: without a compiler it says so in one line, exit 2, before measuring anything (the
    measurements before the C comparison take 17-40 s)."""
    import os
    import subprocess
    import sys
    import time

    environment = dict(os.environ, CC=str(tmp_path / "no-such-cc"))
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "harness", "bench", "--no-sweep"],
                          cwd=tmp_path, env=environment, capture_output=True, text=True,
                          timeout=120)
    elapsed = time.monotonic() - start
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.strip().splitlines() == [
        f"sleigh bench: error: sleigh bench compares with C loops it compiles: no C compiler "
        f"'{tmp_path / 'no-such-cc'}' found (install one, or set $CC)"]
    assert elapsed < 10.0, elapsed
    assert list(tmp_path.iterdir()) == []
