"""Regression of the FMU's outputs against tests/regression/*.csv within the bands of
tests/regression/tolerances.json, and the failure messages when a signal leaves its band."""
from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from harness.regression import (DEFAULT_DIRECTORY, Band, check_references, compare_tables,
                                load_bands, read_table, write_table)
from harness.regression import REGRESSION_SCENARIOS, SignalTable

from helpers.paths import ROOT  # noqa: E402
SLEIGH = ROOT / ".venv" / "bin" / "sleigh"


def test_outputs_match_the_committed_references():
    report = check_references()
    assert {c.scenario for c in report.comparisons} == set(REGRESSION_SCENARIOS)
    assert report.passed, "\n".join(report.messages())
    for comparison in report.comparisons:
        print(comparison.scenario, max(comparison.worst_ratio.values()))


def _perturbed(table: SignalTable, signal: str, time: float, offset: float) -> SignalTable:
    signals = {name: np.array(values, copy=True) for name, values in table.signals.items()}
    index = int(np.argmin(np.abs(table.time - time)))
    signals[signal][index] += offset
    return SignalTable(time=table.time.copy(), signals=signals)


def test_a_perturbed_signal_is_caught_with_signal_time_and_size():
    reference = read_table(DEFAULT_DIRECTORY / "turn.csv")
    bands = load_bands(DEFAULT_DIRECTORY, "turn")
    actual = _perturbed(reference, "theta", 163.0, 1e-3)
    comparison = compare_tables("turn", reference, actual, bands)
    assert not comparison.passed
    assert [d.signal for d in comparison.deviations] == ["theta"]
    deviation = comparison.deviations[0]
    assert deviation.time == 163.0 and deviation.worst_time == 163.0
    assert deviation.difference == pytest.approx(1e-3, rel=1e-9)
    message = deviation.message()
    assert message.startswith("turn: theta left its band at t = 163 s")
    assert "off by +1.00e-03" in message
    theta = reference.signals["theta"][reference.time == 163.0][0]
    assert f"reference {theta:.10g}" in message


def test_first_exit_and_worst_excursion_are_both_reported():
    reference = read_table(DEFAULT_DIRECTORY / "open_loop_A2.csv")
    bands = load_bands(DEFAULT_DIRECTORY, "open_loop_A2")
    actual = _perturbed(_perturbed(reference, "u", 10.0, -2e-6), "u", 30.0, 5e-6)
    (deviation,) = compare_tables("open_loop_A2", reference, actual, bands).deviations
    assert (deviation.time, deviation.worst_time) == (10.0, 30.0)
    assert "at t = 10 s" in deviation.message() and "worst at t = 30 s, off by +5.00e-06" \
        in deviation.message()


def test_a_perturbation_inside_the_band_passes():
    reference = read_table(DEFAULT_DIRECTORY / "turn.csv")
    bands = load_bands(DEFAULT_DIRECTORY, "turn")
    band = bands.get("x", bands["*"])
    index = int(np.argmin(np.abs(reference.time - 200.0)))
    inside = 0.5 * float(band.width(reference.signals["x"][index:index + 1])[0])
    comparison = compare_tables("turn", reference, _perturbed(reference, "x", 200.0, inside), bands)
    assert comparison.passed, comparison.messages()


def test_a_changed_time_grid_is_reported():
    reference = read_table(DEFAULT_DIRECTORY / "open_loop_A2.csv")
    shorter = SignalTable(time=reference.time[:-1],
                          signals={k: v[:-1] for k, v in reference.signals.items()})
    comparison = compare_tables("open_loop_A2", reference, shorter, {"*": Band(1e-8, 1e-8)})
    assert not comparison.passed and "time grid differs" in comparison.problems[0]


def test_csv_round_trip_is_exact(tmp_path):
    table = SignalTable(time=np.array([0.0, 0.5, 1.0]),
                        signals={"a": np.array([1 / 3, -2e-300, np.pi]),
                                 "b": np.array([1e10 / 7, 0.0, -1.0])})
    write_table(tmp_path / "t.csv", table)
    back = read_table(tmp_path / "t.csv")
    assert np.array_equal(back.time, table.time)
    assert all(np.array_equal(back.signals[k], table.signals[k]) for k in table.signals)


def _sleigh(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(SLEIGH), *args], capture_output=True, text=True, timeout=120,
                          cwd=ROOT)


def test_cli_fails_with_exit_1_and_names_the_signal(tmp_path):
    shutil.copy(DEFAULT_DIRECTORY / "tolerances.json", tmp_path)
    reference = read_table(DEFAULT_DIRECTORY / "open_loop_A2.csv")
    write_table(tmp_path / "open_loop_A2.csv", _perturbed(reference, "omega", 25.0, -3e-4))
    done = _sleigh("regression", "--scenario", "open_loop_A2", "--dir", str(tmp_path))
    assert done.returncode == 1, done
    assert "Traceback" not in done.stderr
    assert ("sleigh regression: FAIL open_loop_A2: omega left its band at t = 25 s"
            in done.stderr), done.stderr
    assert "off by +3.00e-04" in done.stderr


def test_cli_missing_reference_is_a_one_line_error(tmp_path):
    shutil.copy(DEFAULT_DIRECTORY / "tolerances.json", tmp_path)
    done = _sleigh("regression", "--scenario", "turn", "--dir", str(tmp_path))
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "--update" in done.stderr
