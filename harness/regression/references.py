"""Regression of the FMU's outputs against committed reference CSVs (``harness/data/regression/``, package data).

Each scenario of :data:`REGRESSION_SCENARIOS` (open loop A = 2,
feedforward A = -1.1403, the integral-control turn; paper Figs. 2-8) is run, sampled
coarsely, and compared signal by signal with ``<directory>/<scenario>.csv``.
A sample passes when

    |actual - reference| <= abs + rel * |reference|

with the band ``(abs, rel)`` of that signal from ``<directory>/tolerances.json``
(a ``default`` band, optionally overridden per scenario and signal; the file documents
why the numbers are what they are).  ``update_references`` rewrites the CSVs
deliberately (``sleigh regression --update``).

The comparison is a tolerance funnel, as in Modelica's library tests (csv-compare, and LBL's
``pyfunnel``, which BuildingsPy uses): around each reference sample ``y_i`` the funnel spans
``y_i -/+ w_i``, its bounds joined linearly, and a signal fails where the actual curve leaves it
(:func:`funnel`, :func:`funnel_errors`).  It is pyfunnel's funnel with no time tolerance (the
actual samples are taken at the reference's own times, checked to 1e-9 s) and with today's band
``w_i = abs + rel |y_i|`` as its y tolerance, where pyfunnel takes ``max(atoly, ltoly |y_i|)``:
the two coincide when ``abs`` or ``rel`` is 0 (tests check the bounds against pyfunnel's
own); otherwise pyfunnel is stricter by at most 2x.  Computed here with numpy rather than by
pyfunnel's binary, which writes five CSVs per signal outside :mod:`harness.fileio`
(``docs/scenarios.md``, "Regression").  Reports: :mod:`harness.regression.report`.

A failure names the scenario, the signal, the first time it left its band and by how
much, and the worst excursion, e.g.::

    turn: theta left its band at t = 163 s: actual 1.2346, reference 1.2336,
    off by 1.0e-03 (band 3.0e-08, 3.3e+04x); worst at t = 170 s, off by 2.1e-03 (7.0e+04x)

SI units throughout (time [s], the signals' own units).
"""
from __future__ import annotations

import csv
from importlib import resources
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..errors import RegressionError, reports_os_errors
from ..fileio import atomic_path
from ..simulation.open_loop import simulate_open_loop

__all__ = ["RegressionError", "Band", "Deviation", "ScenarioComparison", "RegressionReport",
           "SignalFunnel", "funnel", "funnel_errors",
           "DEFAULT_DIRECTORY", "TOLERANCE_FILE", "SignalTable", "REGRESSION_SCENARIOS",
           "run_regression_scenario", "read_table", "write_table", "load_bands",
           "compare_tables", "check_references", "update_references"]

#: The committed references, shipped as package data (``harness/data/regression/``).
DEFAULT_DIRECTORY = Path(str(resources.files("harness") / "data" / "regression"))
TOLERANCE_FILE = "tolerances.json"
#: Two tables' sample times must agree to this [s].
TIME_MATCH = 1e-9



@dataclass(frozen=True, eq=False)
class SignalTable:
    """Named signals sampled at common times: ``time`` [s] and ``signals[name]`` (SI)."""

    time: NDArray[np.float64]
    signals: Mapping[str, NDArray[np.float64]]


def _resample(time: NDArray[np.float64], signals: Mapping[str, NDArray[np.float64]],
              interval: float) -> SignalTable:
    """Keep the samples at multiples of ``interval`` [s] (which lie on the grid)."""
    wanted = np.arange(0.0, time[-1] + 0.5 * interval, interval)
    index = np.searchsorted(time, wanted - 1e-9 * np.maximum(1.0, wanted))
    if np.any(index >= time.size) or np.any(np.abs(time[index] - wanted) > 1e-6):
        raise RegressionError(f"sampling interval {interval:g} s is not on the communication grid")
    return SignalTable(time=wanted, signals={k: np.asarray(v)[index] for k, v in signals.items()})


def _open_loop_a2(fmu_path: str | Path | None) -> SignalTable:
    """Paper Figs. 2-4: A = 2, Omega = 1, 50 s from rest; every 0.5 s."""
    run = simulate_open_loop(2.0, 1.0, 50.0, 0.05, fmu_path=fmu_path)
    return _resample(run.time, run.signals(), 0.5)


def _feedforward_vnet02(fmu_path: str | Path | None) -> SignalTable:
    """Paper Figs. 5-6: A from the feedforward solve for v_net = 0.2 (A = -1.1403), 100 s."""
    from ..analysis.feedforward import solve_feedforward

    amplitude = solve_feedforward(0.2, 1.0).amplitude
    run = simulate_open_loop(amplitude, 1.0, 100.0, 0.05, fmu_path=fmu_path)
    return _resample(run.time, run.signals(), 1.0)


def _turn(fmu_path: str | Path | None) -> SignalTable:
    """Paper Figs. 7-8: the integral-control turn, default TurnConfig; every 1 s."""
    from ..simulation.turn import TurnConfig, run_turn

    result = run_turn(TurnConfig(fmu_path=fmu_path))
    return _resample(result.time, result.signals(), 1.0)


#: Regression scenarios: name -> function(fmu_path) returning the coarse signal table.
REGRESSION_SCENARIOS: Mapping[str, Callable[[str | Path | None], SignalTable]] = {
    "open_loop_A2": _open_loop_a2,
    "feedforward_vnet02": _feedforward_vnet02,
    "turn": _turn,
}


def run_regression_scenario(name: str, fmu_path: str | Path | None = None) -> SignalTable:
    """Run the named regression scenario (see :data:`REGRESSION_SCENARIOS`)."""
    try:
        runner = REGRESSION_SCENARIOS[name]
    except KeyError:
        known = ", ".join(REGRESSION_SCENARIOS)
        raise RegressionError(f"unknown scenario {name!r} (known: {known})") from None
    return runner(fmu_path)



@dataclass(frozen=True)
class Band:
    """Tolerance band of one signal: |actual - reference| <= abs + rel |reference| (signal units)."""

    abs: float
    rel: float

    def width(self, reference: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.abs + self.rel * np.abs(reference)


@dataclass(frozen=True, eq=False)
class SignalFunnel:
    """One signal against its funnel, at the reference's sample times.

    Attributes:
        time [s]; reference, actual, lower, upper (the funnel's bounds), error (how far
        ``actual`` lies outside the funnel, 0 inside), all in the signal's units.
    """

    time: NDArray[np.float64]
    reference: NDArray[np.float64]
    actual: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    error: NDArray[np.float64]

    @property
    def passed(self) -> bool:
        return bool(np.all(self.error == 0.0))


def funnel(reference: NDArray[np.float64], band: Band) -> tuple[NDArray[np.float64],
                                                                NDArray[np.float64]]:
    """The funnel's (lower, upper) bounds at the reference samples: ``y_i -/+ (abs + rel
    |y_i|)`` (pyfunnel's funnel with no time tolerance; see the module docstring)."""
    ref = np.asarray(reference, dtype=float)
    width = band.width(ref)
    return ref - width, ref + width


def funnel_errors(actual: NDArray[np.float64], lower: NDArray[np.float64],
                  upper: NDArray[np.float64]) -> NDArray[np.float64]:
    """How far each actual sample lies outside ``[lower, upper]`` (0 inside; inf for a
    non-finite sample), in the signal's units, as pyfunnel's ``errors.csv``."""
    act = np.asarray(actual, dtype=float)
    with np.errstate(invalid="ignore"):
        error = np.maximum(np.maximum(act - upper, lower - act), 0.0)
    return np.where(np.isfinite(act), error, np.inf)


@dataclass(frozen=True)
class Deviation:
    """One signal outside its band.

    Attributes:
        scenario, signal: names.
        time: first sample time outside the band [s]; actual, reference, difference, band
            at that sample (difference = actual - reference).
        worst_time, worst_difference, worst_ratio: the largest |difference| / band.
    """

    scenario: str
    signal: str
    time: float
    actual: float
    reference: float
    difference: float
    band: float
    worst_time: float
    worst_difference: float
    worst_ratio: float

    def message(self) -> str:
        first_ratio = abs(self.difference) / self.band
        return (f"{self.scenario}: {self.signal} left its band at t = {self.time:g} s: "
                f"actual {self.actual:.10g}, reference {self.reference:.10g}, "
                f"off by {self.difference:+.2e} (band {self.band:.1e}, {first_ratio:.2g}x); "
                f"worst at t = {self.worst_time:g} s, off by {self.worst_difference:+.2e} "
                f"({self.worst_ratio:.2g}x the band)")


@dataclass(frozen=True)
class ScenarioComparison:
    """The comparison of one scenario.

    Attributes:
        scenario: name.
        problems: structural mismatches (time grid, missing signals), one line each.
        deviations: signals outside their bands.
        worst_ratio: per signal, max |difference| / band (< 1 passes).
        funnels: per compared signal, the reference, actual and funnel
            (:class:`SignalFunnel`) for the reports.
    """

    scenario: str
    problems: tuple[str, ...]
    deviations: tuple[Deviation, ...]
    worst_ratio: Mapping[str, float]
    funnels: Mapping[str, SignalFunnel] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return not self.problems and not self.deviations

    def messages(self) -> list[str]:
        return list(self.problems) + [d.message() for d in self.deviations]


@dataclass(frozen=True)
class RegressionReport:
    """All scenarios' comparisons."""

    comparisons: tuple[ScenarioComparison, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.comparisons)

    def messages(self) -> list[str]:
        return [m for c in self.comparisons for m in c.messages()]


# -- files --------------------------------------------------------------------

def write_table(path: Path, table: SignalTable) -> None:
    """Write ``time`` and the signals as CSV, full double precision (``%.17g``), atomically
    (:func:`harness.fileio.atomic_path`: an interrupted update leaves the old file)."""
    names = list(table.signals)
    columns = [np.asarray(table.time)] + [np.asarray(table.signals[n]) for n in names]
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as temporary, temporary.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow([defaults.TIME_COLUMN] + names)
        for row in zip(*columns):
            writer.writerow([format(float(v), ".17g") for v in row])


def read_table(path: Path) -> SignalTable:
    """Read a CSV written by :func:`write_table`."""
    if not path.is_file():
        raise RegressionError(f"no reference {path} (run 'sleigh regression --update' to create it)")
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows or rows[0][:1] != ["time"]:
        raise RegressionError(f"{path}: first line must be a header starting with 'time'")
    header = rows[0]
    try:
        data = np.array([[float(v) for v in row] for row in rows[1:]], dtype=float)
    except ValueError as exc:
        raise RegressionError(f"{path}: not numeric ({exc})") from None
    if data.ndim != 2 or data.shape[0] == 0 or data.shape[1] != len(header):
        raise RegressionError(f"{path}: expected rows of {len(header)} numbers")
    return SignalTable(time=data[:, 0], signals={n: data[:, i + 1] for i, n in enumerate(header[1:])})


def load_bands(directory: Path, scenario: str) -> dict[str, Band]:
    """Per-signal bands of ``scenario`` from ``directory/tolerances.json`` (key ``"*"`` = default)."""
    path = directory / TOLERANCE_FILE
    if not path.is_file():
        raise RegressionError(f"no tolerance file {path}")
    try:
        spec = json.loads(path.read_text())
        default = spec["default"]
        bands = {"*": Band(float(default["abs"]), float(default["rel"]))}
        for signal, band in spec.get("scenarios", {}).get(scenario, {}).items():
            bands[signal] = Band(float(band["abs"]), float(band["rel"]))
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise RegressionError(f"{path}: malformed ({type(exc).__name__}: {exc})") from None
    for name, band in bands.items():
        if not (math.isfinite(band.abs) and math.isfinite(band.rel)) or band.abs < 0 or band.rel < 0:
            raise RegressionError(f"{path}: band of {scenario}/{name} must be finite and >= 0")
        if band.abs == 0 and band.rel == 0:
            raise RegressionError(f"{path}: band of {scenario}/{name} is empty")
        for part, cap in (("abs", defaults.MAX_REGRESSION_BAND_ABS), ("rel", defaults.MAX_REGRESSION_BAND_REL)):
            value = getattr(band, part)
            if value > cap:
                raise RegressionError(f"{path}: band of {scenario}/{name} has {part} = {value!r}, "
                                      f"above the cap {cap:g} (a band that wide tests nothing)")
    return bands


# -- comparison ---------------------------------------------------------------

def compare_tables(scenario: str, reference: SignalTable, actual: SignalTable,
                   bands: Mapping[str, Band]) -> ScenarioComparison:
    """Compare ``actual`` with ``reference`` signal by signal (``bands["*"]`` the default)."""
    problems: list[str] = []
    ref_time, act_time = np.asarray(reference.time), np.asarray(actual.time)
    if ref_time.shape != act_time.shape:
        problems.append(f"{scenario}: time grid differs: reference has {ref_time.size} samples "
                        f"({ref_time[0]:g}..{ref_time[-1]:g} s), actual {act_time.size} "
                        f"({act_time[0]:g}..{act_time[-1]:g} s)")
        return ScenarioComparison(scenario, tuple(problems), (), {})
    mismatch = np.flatnonzero(np.abs(ref_time - act_time) > TIME_MATCH)
    if mismatch.size:
        i = int(mismatch[0])
        problems.append(f"{scenario}: time grid differs at sample {i}: reference t = "
                        f"{ref_time[i]:.12g} s, actual {act_time[i]:.12g} s")
        return ScenarioComparison(scenario, tuple(problems), (), {})
    for name in reference.signals:
        if name not in actual.signals:
            problems.append(f"{scenario}: signal {name} is in the reference but not produced")
    for name in actual.signals:
        if name not in reference.signals:
            problems.append(f"{scenario}: signal {name} is produced but has no reference "
                            "(run 'sleigh regression --update')")
    deviations: list[Deviation] = []
    worst: dict[str, float] = {}
    funnels: dict[str, SignalFunnel] = {}
    for name, ref in reference.signals.items():
        if name not in actual.signals:
            continue
        ref = np.asarray(ref, dtype=float)
        act = np.asarray(actual.signals[name], dtype=float)
        band = bands.get(name, bands["*"])
        width = band.width(ref)
        lower, upper = funnel(ref, band)
        errors = funnel_errors(act, lower, upper)
        funnels[name] = SignalFunnel(ref_time, ref, act, lower, upper, errors)
        difference = act - ref
        ratio = np.where(np.isfinite(difference), np.abs(difference) / width, np.inf)
        worst[name] = float(np.max(ratio))
        outside = np.flatnonzero(errors > 0.0)
        if outside.size == 0:
            continue
        i, j = int(outside[0]), int(np.argmax(ratio))
        deviations.append(Deviation(
            scenario=scenario, signal=name, time=float(ref_time[i]), actual=float(act[i]),
            reference=float(ref[i]), difference=float(difference[i]), band=float(width[i]),
            worst_time=float(ref_time[j]), worst_difference=float(difference[j]),
            worst_ratio=float(ratio[j])))
    return ScenarioComparison(scenario, tuple(problems), tuple(deviations), worst, funnels)


def _scenario_names(names: Iterable[str] | None) -> list[str]:
    chosen = list(REGRESSION_SCENARIOS) if names is None else list(names)
    unknown = [n for n in chosen if n not in REGRESSION_SCENARIOS]
    if unknown:
        raise RegressionError(f"unknown scenario(s) {', '.join(unknown)} "
                              f"(known: {', '.join(REGRESSION_SCENARIOS)})")
    return chosen


@reports_os_errors
def check_references(names: Sequence[str] | None = None, directory: Path | None = None,
                     fmu_path: str | Path | None = None) -> RegressionReport:
    """Run the scenarios and compare each with its reference CSV."""
    folder = Path(directory) if directory is not None else DEFAULT_DIRECTORY
    comparisons = []
    for name in _scenario_names(names):
        reference = read_table(folder / f"{name}.csv")
        bands = load_bands(folder, name)
        comparisons.append(compare_tables(name, reference, run_regression_scenario(name, fmu_path),
                                          bands))
    return RegressionReport(tuple(comparisons))


@reports_os_errors
def update_references(names: Sequence[str] | None = None, directory: Path | None = None,
                      fmu_path: str | Path | None = None) -> list[Path]:
    """Run the scenarios and (re)write their reference CSVs; the written paths."""
    folder = Path(directory) if directory is not None else DEFAULT_DIRECTORY
    written = []
    for name in _scenario_names(names):
        path = folder / f"{name}.csv"
        write_table(path, run_regression_scenario(name, fmu_path))
        written.append(path)
    return written
