"""Regression references of scenario files: the ``[regression]`` CSV of each scenario
(the regression layer: it uses :mod:`harness.scenarios` and :mod:`harness.regression.references`).

The run is resampled every ``interval`` seconds (default 1 s; each sample must be a
communication point) and compared signal by signal with the reference CSV (relative to the
scenario file) using the band ``abs + rel |reference|`` of its ``[regression]`` table (default
1e-8, 1e-8, as the packaged references), by :func:`harness.regression.references.compare_tables`.
Signals compared: every FMU output, theta_bar, theta_r (unless law = "none"), T_I and the
total torque.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable

import numpy as np

from ..errors import RegressionError, reports_os_errors
from ..fmu.plant import OUTPUT_NAMES
from .references import Band, ScenarioComparison, SignalTable, compare_tables, read_table, write_table
from ..scenarios.run import ScenarioResult, run_scenario
from ..scenarios.spec import Scenario, load_scenario

__all__ = ["REGRESSION_SIGNALS", "scenario_files", "scenario_table", "check_scenario",
           "update_scenario", "with_references", "compare_result"]

REGRESSION_SIGNALS = OUTPUT_NAMES + ("theta_mean", "theta_reference", "heading_torque", "torque")


def scenario_files(directory: Path) -> list[Path]:
    """The ``*.toml`` files of ``directory``, sorted (none if it does not exist)."""
    return sorted(Path(directory).glob("*.toml")) if Path(directory).is_dir() else []


def scenario_table(result: ScenarioResult, interval: float) -> SignalTable:
    time = result.run.time
    wanted = np.arange(0.0, time[-1] + 0.5 * interval, interval)
    index = np.clip(np.searchsorted(time, wanted - 1e-9 * np.maximum(1.0, wanted)), 0, time.size - 1)
    if np.any(np.abs(time[index] - wanted) > 1e-6):
        raise RegressionError(f"{result.scenario.file}: regression.interval {interval:g} s is not "
                              "on the communication grid")
    names = [n for n in REGRESSION_SIGNALS
             if n != "theta_reference" or result.scenario.heading.law != "none"]
    return SignalTable(time=wanted, signals={n: np.asarray(result.signals[n])[index]
                                             for n in names})


def _settings(scenario: Scenario):
    if scenario.regression is None:
        raise RegressionError(f"{scenario.file}: no [regression] table")
    return scenario.regression


@reports_os_errors
def check_scenario(path: Path, fmu_path: str | Path | None = None) -> ScenarioComparison:
    """Run the scenario file and compare it with its ``[regression]`` reference."""
    scenario = load_scenario(path)
    _settings(scenario)  # refuses a file without a [regression] table
    if fmu_path is not None:
        from dataclasses import replace

        scenario = replace(scenario, fmu=Path(fmu_path))
    return compare_result(run_scenario(scenario))


def compare_result(result: ScenarioResult) -> ScenarioComparison:
    """Compare a scenario's run with its ``[regression]`` reference."""
    settings = _settings(result.scenario)
    reference = read_table(settings.reference)
    actual = scenario_table(result, settings.interval)
    return compare_tables(result.scenario.name, reference, actual,
                          {"*": Band(settings.abs, settings.rel)})


@reports_os_errors
def update_scenario(path: Path, fmu_path: str | Path | None = None) -> Path:
    """Run the scenario file and (re)write its reference CSV; the path written."""
    scenario = load_scenario(path)
    settings = _settings(scenario)
    if fmu_path is not None:
        from dataclasses import replace

        scenario = replace(scenario, fmu=Path(fmu_path))
    write_table(settings.reference, scenario_table(run_scenario(scenario), settings.interval))
    return settings.reference


def with_references(paths: Iterable[Path]) -> list[Path]:
    """The files among ``paths`` that have a [regression] table."""
    return [p for p in paths if load_scenario(p).regression is not None]
