"""Speed of the sweep against C, and how sweeps scale (issue 13; part of ``sleigh bench``).

* ``shooting``: :func:`harness.analysis.limit_cycle.find_limit_cycle` per ``(A, Omega)``
  point (one reused plant, no harmonic balance, as a sweep's worker does) against the same
  shooting written in C, ``harness/bench/c/shooting_loop.c`` (compiled here with the system C
  compiler and fmpy's FMI headers, run on the ``.so`` unpacked from the same FMU), over the
  same points.  Runs are interleaved (Python, C, Python, C, ...) so that both see the same
  machine load; medians per point are reported with the load average, the forcing periods
  integrated per point by each, and the largest ``|u0|``, ``|v_net|`` difference between
  the two (they run the same algorithm; ~1e-13).
* ``scaling``: wall time and peak memory (``VmHWM``, the process's own peak resident set)
  of whole sweeps (:func:`harness.sweeps.run.run_sweep`, CSV, journal and provenance) of
  ``1k, 10k, 100k`` points of a grid at small ``A`` and large ``Omega`` (every point a real
  shooting), each in a fresh process, so the peak is that sweep's own; and the same grid
  over a Dask cluster of 2 single-threaded workers (``dask scheduler`` and ``dask worker``
  processes on 127.0.0.1) against 1 local worker (parallel efficiency ``t_1 / (2 t_2)``),
  twice: the first sweep on the new cluster (its workers import the harness and unpack the
  FMU) and a second one, with the load average.  Each is a whole sweep in a fresh process
  (connection, shipping of the FMU, CSV), so its fixed costs are in the efficiency.

* ``sweep_floor`` (:func:`sweep_against_floor`, ``sleigh bench --sweep``): the WHOLE grid
  (default Fig. 9's, 1640 points) by :func:`harness.sweeps.run.run_sweep` on 1 and on 2
  workers against the C floor of the best shooting algorithm,
  ``harness/bench/c/shooting_floor.c``, compiled with the FMU's own model sources (its
  ``sources/`` folder): from rest (4 transient periods of the reduced system) or from the
  converged grid neighbour, Newton from the first iterate with the 2x2 monodromy from the
  variational equations (one 6-state period an iteration), one sampled period; per point
  the ms, periods and RHS evaluations of each, the ratio and the 2-worker efficiency.

Targets (issue 13): the sweep <= 2x the C loop per point; time linear and memory flat in
the points; Dask on 2 cores >= 80 % efficient on an idle machine.  Issue 20: the whole
Fig. 9 grid on 1 worker <= 2x the floor, a median of <= 8 periods a point, 2-worker
efficiency >= 90 %.

Why this module is long: the three sweep benchmarks share the C compilation of a bench
loop, the interleaved medians and the side-by-side table; apart, each would repeat them.
"""
from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import HarnessError
from .closed_loop import C_SOURCE_FOLDER, compile_reference_loop

__all__ = ["shooting_against_c", "sweep_scaling", "dask_efficiency", "sweep_speed_table",
           "TARGET_RATIO", "SCALING_COUNTS", "FloorRun", "ShootingFloor", "sweep_against_floor",
           "sweep_floor_table"]

TARGET_RATIO = 2.0
#: Parallel efficiency ``t_1 / (2 t_2)`` of a sweep on 2 Dask workers, idle 2-core machine.
TARGET_DASK_EFFICIENCY = 0.8
#: "Linear": the time per point of the largest scaling sweep over the smallest's within this.
LINEAR_BAND = (0.8, 1.25)
#: "Flat": the peak resident memory of the largest scaling sweep at most this above the
#: smallest's [MB] (a sweep that held its rows would add ~85 MB at 100k points).
FLAT_MB = 10.0
#: Points of the scaling sweeps.
SCALING_COUNTS = (1_000, 10_000, 100_000)
#: The scaling grid: ``n_A`` amplitudes in [SCALING_A_LO, SCALING_A_HI] N m times 100 omegas in
#: [SCALING_OMEGA_LO, SCALING_OMEGA_HI] rad/s (small cycles, fast shootings).
SCALING_A_LO, SCALING_A_HI = 0.01, 1.0
SCALING_OMEGA_LO, SCALING_OMEGA_HI = 15.0, 20.0
SCALING_OMEGAS = 100
C_SOURCE = C_SOURCE_FOLDER / "shooting_loop.c"


def fig9_points(resolution: tuple[int, int] = (41, 40)) -> list[tuple[float, float]]:
    """The Fig. 9 grid ``A = 0:40:n_A x Omega = 0.5:20:n_Omega``, amplitude-major."""
    return [(float(a), float(w)) for a in np.linspace(0.0, 40.0, resolution[0])
            for w in np.linspace(0.5, 20.0, resolution[1])]


def shooting_against_c(fmu_path: str | Path, points: Sequence[tuple[float, float]],
                       repeats: int = 5) -> dict[str, Any]:
    """Per-point cost of the shooting, harness vs C over the same .so, interleaved medians."""
    from ..analysis.limit_cycle import find_limit_cycle
    from ..fmu.plant import (SENSITIVITY_NAMES, SENSITIVITY_SWITCH, START_NAMES, STATE_NAMES,
                             open_plant)

    with tempfile.TemporaryDirectory(prefix="sleigh-sweep-speed-") as tmp, \
            open_plant(fmu_path) as plant:
        folder = Path(tmp)
        binary = compile_reference_loop(C_SOURCE, folder)
        np.asarray(points, dtype="<f8").tofile(folder / "points.bin")
        p, tol = plant.params, plant.tolerances
        vrs = ",".join(str(plant.vr[n]) for n in START_NAMES + STATE_NAMES
                       + (SENSITIVITY_SWITCH,) + SENSITIVITY_NAMES)
        parameters = ",".join(repr(float(v)) for v in (p.mass, p.inertia, p.rotor_inertia,
                                                        p.wheel_offset, p.damping,
                                                        tol.rel_tol, tol.abs_tol))
        command = [str(binary), str(plant._binary_path()), plant.model_description.guid,
                   str(folder / "points.bin"), str(folder / "out.bin"), "1", vrs, parameters]

        def python_run() -> list[Any]:
            return [find_limit_cycle(a, w, plant=plant, with_hb_error=False) for a, w in points]

        cycles = python_run()  # warm-up
        python_ms, c_ms, loads = [], [], [os.getloadavg()]
        c_result: dict[str, Any] = {}
        for _ in range(repeats):
            start = time.perf_counter()
            cycles = python_run()
            python_ms.append((time.perf_counter() - start) / len(points) * 1e3)
            done = subprocess.run(command, capture_output=True, text=True)
            if done.returncode != 0:
                raise HarnessError(f"the C shooting loop failed: {done.stderr.strip()}")
            c_result = json.loads(done.stdout)
            c_ms.append(float(c_result["median_ms"]))
            loads.append(os.getloadavg())
        c_rows = np.fromfile(folder / "out.bin", dtype="<f8").reshape(-1, 5)
    converged = [bool(c.converged) and bool(row[0]) for c, row in zip(cycles, c_rows)]
    mismatch = sum(bool(c.converged) != bool(row[0]) for c, row in zip(cycles, c_rows))
    du0 = max((abs(c.u0 - row[1]) for c, row, ok in zip(cycles, c_rows, converged) if ok),
              default=0.0)
    dvnet = max((max(abs(c.vnet - row[2]), abs(c.vnet_signed - row[3]))
                 for c, row, ok in zip(cycles, c_rows, converged) if ok), default=0.0)
    python_median, c_median = statistics.median(python_ms), statistics.median(c_ms)
    return {"points": len(points), "harness_ms": python_median, "c_ms": c_median,
            "ratio": python_median / c_median, "target_ratio": TARGET_RATIO,
            "harness_periods_per_point": sum(c.periods for c in cycles) / len(points),
            "c_periods_per_point": float(c_result["periods_per_point"]),
            "harness_samples_ms": python_ms, "c_samples_ms": c_ms,
            "max_abs_u0_difference": float(du0), "max_abs_vnet_difference": float(dvnet),
            "converged_mismatch": int(mismatch),
            "load_average": os.getloadavg(), "load_averages": loads}


def scaling_grid(points: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The scaling grid of ``points`` points (a multiple of SCALING_OMEGAS)."""
    n_a = max(1, points // SCALING_OMEGAS)
    return (tuple(float(a) for a in np.linspace(SCALING_A_LO, SCALING_A_HI, n_a)),
            tuple(float(w) for w in np.linspace(SCALING_OMEGA_LO, SCALING_OMEGA_HI,
                                                SCALING_OMEGAS)))


#: One sweep in a fresh process: prints wall time, peak RSS and failures as JSON.
_CHILD = """
import json, resource, sys, time
from harness.sweeps.run import run_sweep
from harness.sweeps.spec import SweepGrid
from harness.bench.sweep import scaling_grid
points, workers = int(sys.argv[1]), int(sys.argv[2])
scheduler, out, fmu = sys.argv[3] or None, sys.argv[4], sys.argv[5] or None
amplitudes, omegas = scaling_grid(points)
grid = SweepGrid(amplitudes, omegas)
start = time.perf_counter()
result = run_sweep(grid, out, workers=None if scheduler else workers, scheduler=scheduler,
                   fmu_path=fmu, progress=False)
wall = time.perf_counter() - start
try:  # this process's own peak (ru_maxrss would include the forked parent's, on Linux)
    with open("/proc/self/status") as status:
        peak = next(float(l.split()[1]) for l in status if l.startswith("VmHWM:")) / 1024.0
except (OSError, StopIteration, ValueError):
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
print(json.dumps({"points": grid.size, "wall_s": wall, "sweep_wall_s": result.wall_time,
                  "failed": result.failed, "peak_rss_mb": peak}))
"""


def _child_sweep(points: int, workers: int, out: Path, fmu_path: str | Path | None,
                 scheduler: str | None = None) -> dict[str, Any]:
    loads = [os.getloadavg()]
    done = subprocess.run([sys.executable, "-c", _CHILD, str(points), str(workers),
                           scheduler or "", str(out), str(fmu_path or "")],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise HarnessError(f"the scaling sweep of {points} points failed: "
                           f"{done.stderr.strip().splitlines()[-1:]}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    loads.append(os.getloadavg())
    result["load_average"] = loads
    result["ms_per_point"] = result["wall_s"] / result["points"] * 1e3
    return result


def sweep_scaling(counts: Sequence[int] = SCALING_COUNTS, *, workers: int = 1,
                  fmu_path: str | Path | None = None) -> dict[str, Any]:
    """Wall time and peak memory of the scaling sweeps of ``counts`` points (fresh processes)."""
    rows = []
    with tempfile.TemporaryDirectory(prefix="sleigh-scaling-") as tmp:
        for n in counts:
            rows.append(_child_sweep(n, workers, Path(tmp) / f"sweep_{n}.csv", fmu_path))
    return {"workers": workers, "grid": {"A": [SCALING_A_LO, SCALING_A_HI],
                                         "Omega": [SCALING_OMEGA_LO, SCALING_OMEGA_HI],
                                         "omegas": SCALING_OMEGAS},
            "runs": rows}


def _dask(args: list[str], cwd: Path) -> subprocess.Popen:
    """A ``dask`` command-line process (scheduler or worker) in its own session."""
    dask = Path(sys.executable).with_name("dask")
    return subprocess.Popen([str(dask) if dask.exists() else "dask", *args], cwd=cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def _stop(process: subprocess.Popen) -> None:
    process.terminate()
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def dask_efficiency(points: int = 1_000, *, fmu_path: str | Path | None = None,
                    timeout: float = 60.0) -> dict[str, Any]:
    """The same sweep on 1 local worker and on a Dask cluster of 2 single-threaded workers
    (``dask scheduler`` and 2 ``dask worker`` processes on 127.0.0.1, started and stopped
    here); parallel efficiency ``t_1 / (2 t_2)``, cluster start-up excluded, with the load."""
    from distributed import Client

    with tempfile.TemporaryDirectory(prefix="sleigh-dask-") as tmp:
        folder = Path(tmp)
        serial = _child_sweep(points, 1, folder / "serial.csv", fmu_path)
        info = folder / "scheduler.json"
        processes = [_dask(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                            "--scheduler-file", str(info)], folder)]
        try:
            deadline = time.monotonic() + timeout
            while not (info.exists() and info.stat().st_size > 0):
                if time.monotonic() > deadline or processes[0].poll() is not None:
                    raise HarnessError("the Dask scheduler of the benchmark did not start")
                time.sleep(0.05)
            time.sleep(0.2)
            address = json.loads(info.read_text())["address"]
            for k in range(2):
                processes.append(_dask(["worker", address, "--name", f"bench-{k}", "--nthreads",
                                        "1", "--no-nanny", "--no-dashboard"], folder))
            with Client(address, timeout=timeout, set_as_default=False) as client:
                client.wait_for_workers(2, timeout=timeout)
            parallel = _child_sweep(points, 0, folder / "dask.csv", fmu_path, scheduler=address)
            again = _child_sweep(points, 0, folder / "dask2.csv", fmu_path, scheduler=address)
        finally:
            for process in reversed(processes):
                _stop(process)
        serial_text = (folder / "serial.csv").read_text()
        identical = all((folder / name).read_text() == serial_text
                        for name in ("dask.csv", "dask2.csv"))
    return {"points": points, "serial_s": serial["wall_s"], "dask_2_workers_s": parallel["wall_s"],
            "efficiency": serial["wall_s"] / (2.0 * parallel["wall_s"]),
            "dask_2_workers_warm_s": again["wall_s"],
            "efficiency_warm": serial["wall_s"] / (2.0 * again["wall_s"]),
            "identical_rows": identical, "cores": os.cpu_count(),
            "load_average_serial": serial["load_average"],
            "load_average_dask": parallel["load_average"],
            "load_average_dask_warm": again["load_average"]}


def _met(ok: bool) -> str:
    return "  met" if ok else "  NOT met"


def sweep_speed_table(shooting: dict[str, Any] | None, scaling: dict[str, Any] | None = None,
                      dask: dict[str, Any] | None = None) -> list[str]:
    """Lines for ``sleigh bench``: harness vs the C shooting loop; scaling when measured."""
    lines: list[str] = []
    if shooting is not None:
        load = ", ".join(f"{v:.2f}" for v in shooting["load_average"])
        lines += [
            f"sweep shooting against C (issue 13), {shooting['points']} points, load average {load}",
            f"{'  per point, harness (find_limit_cycle)':<44}{shooting['harness_ms']:9.3f} ms "
            f"({shooting['harness_periods_per_point']:.1f} periods)",
            f"{'  per point, C over the same .so':<44}{shooting['c_ms']:9.3f} ms "
            f"({shooting['c_periods_per_point']:.1f} periods)",
            f"{'  ratio harness / C (target <= 2)':<44}{shooting['ratio']:9.2f}"
            f"{_met(shooting['ratio'] <= TARGET_RATIO)}",
            f"{'  max |u0|, |v_net| harness - C':<44}{shooting['max_abs_u0_difference']:9.1e}, "
            f"{shooting['max_abs_vnet_difference']:.1e} m/s",
        ]
    if scaling is not None:
        lines.append(f"sweep scaling, {scaling['workers']} worker(s), fresh process per sweep")
        for run in scaling["runs"]:
            lines.append(f"  {run['points']:>7} points {run['wall_s']:9.2f} s "
                         f"{run['ms_per_point']:7.3f} ms/point  peak {run['peak_rss_mb']:7.1f} MB"
                         f"  load {run['load_average'][-1][0]:.2f}")
        runs = scaling["runs"]
        if len(runs) > 1:
            first, last = runs[0], runs[-1]
            time_ratio = last["ms_per_point"] / first["ms_per_point"]
            growth = last["peak_rss_mb"] - first["peak_rss_mb"]
            lines += [
                f"{'  time per point, largest / smallest':<44}{time_ratio:9.2f}"
                f"{_met(LINEAR_BAND[0] <= time_ratio <= LINEAR_BAND[1])} (linear: "
                f"{LINEAR_BAND[0]:g}..{LINEAR_BAND[1]:g})",
                f"{'  peak memory, largest - smallest':<44}{growth:9.1f} MB"
                f"{_met(growth <= FLAT_MB)} (flat: <= {FLAT_MB:g} MB over "
                f"{last['points'] // first['points']}x the points)",
            ]
    if dask is not None:
        lines += [
            f"Dask, 2 single-threaded workers on {dask['cores']} cores, {dask['points']} points "
            f"(target >= {TARGET_DASK_EFFICIENCY:.0%} on an idle machine)",
            f"{'  1 local worker':<44}{dask['serial_s']:9.2f} s  load "
            f"{dask['load_average_serial'][-1][0]:.2f}",
            f"{'  Dask, first sweep on the new cluster':<44}{dask['dask_2_workers_s']:9.2f} s  "
            f"efficiency {dask['efficiency']:.0%}{_met(dask['efficiency'] >= TARGET_DASK_EFFICIENCY)}"
            f"  load {dask['load_average_dask'][-1][0]:.2f}",
            f"{'  Dask, second sweep (workers warm)':<44}{dask['dask_2_workers_warm_s']:9.2f} s  "
            f"efficiency {dask['efficiency_warm']:.0%}"
            f"{_met(dask['efficiency_warm'] >= TARGET_DASK_EFFICIENCY)}  load "
            f"{dask['load_average_dask_warm'][-1][0]:.2f}",
            f"{'  CSVs identical to the local one':<44}{dask['identical_rows']!s:>9}",
        ]
    return lines


# -- the whole grid against the algorithmic floor (`sleigh bench --sweep`) ------------------

FLOOR_SOURCE = C_SOURCE_FOLDER / "shooting_floor.c"
#: The FMU's own sources the floor is compiled with (from the FMU's ``sources/`` folder).
FLOOR_FMU_SOURCES = ("sleigh_model.c", "dopri54.c", "sleigh_math.c")
#: Columns of the floor's per-point rows (:attr:`FloorRun.rows`).
FLOOR_COLUMNS = ("converged", "u", "w", "u0", "vnet", "vnet_signed", "periods",
                 "rhs_evaluations", "max_multiplier")
#: Starts of the floor: from rest (4 transient periods), or the converged grid neighbour.
FLOOR_MODES = ("rest", "warm")
#: Targets of issue 20 for the harness's sweep of the whole Fig. 9 grid on 1 worker.
TARGET_FLOOR_RATIO = 2.0
TARGET_MEDIAN_PERIODS = 8
TARGET_EFFICIENCY = 0.9
#: Why the harness's column of RHS evaluations is empty.
HARNESS_RHS_NOTE = ("the FMU exposes no RHS counter variable (it logs the count only at "
                    "fmi2Terminate)")


@dataclass(frozen=True, eq=False)
class FloorRun:
    """One timed run of the C floor over a grid.

    Attributes:
        mode: ``"rest"`` or ``"warm"`` (:data:`FLOOR_MODES`); points: grid points;
        ms: wall time per point [ms]; median_periods, mean_periods: period-equivalents per
        point (every period integrated, of 2, 6 or 7 states); median_rhs_evaluations,
        mean_rhs_evaluations: right-hand-side evaluations per point; rows: ``points x 9``,
        the columns :data:`FLOOR_COLUMNS` (``u, w``: the cycle's state at forcing phase 0).
    """

    mode: str
    points: int
    ms: float
    median_periods: float
    mean_periods: float
    median_rhs_evaluations: float
    mean_rhs_evaluations: float
    rows: NDArray[np.float64]


class ShootingFloor:
    """``harness/bench/c/shooting_floor.c`` compiled with the FMU's own model sources
    (:data:`FLOOR_FMU_SOURCES`, read from its ``sources/`` folder) in a temporary folder;
    a context manager.  The FMU's default parameters and :class:`~harness.fmu.plant.Tolerances`."""

    def __init__(self, fmu_path: str | Path | None = None) -> None:
        from ..fmu.plant import default_fmu_path

        self._tmp = tempfile.TemporaryDirectory(prefix="sleigh-floor-")
        try:
            folder = Path(self._tmp.name)
            sources = _unpack_sources(Path(fmu_path) if fmu_path else default_fmu_path(),
                                      folder / "sources")
            self.binary = compile_reference_loop(
                FLOOR_SOURCE, folder, [sources / name for name in FLOOR_FMU_SOURCES], sources)
        except BaseException:
            self._tmp.cleanup()
            raise
        self.folder = folder

    def __enter__(self) -> "ShootingFloor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._tmp.cleanup()

    def run(self, points: Sequence[tuple[float, float]], row_length: int, mode: str = "rest",
            repeats: int = 1) -> FloorRun:
        """Shoot every ``(A [N m], Omega [rad/s])`` of ``points`` (amplitude-major rows of
        ``row_length``; ``warm`` starts from the previous point of the row, else the one
        above); the median of ``repeats`` timed passes."""
        from ..fmu.plant import Tolerances
        from ..parameters import SleighParameters

        if mode not in FLOOR_MODES:
            raise HarnessError(f"the floor's mode must be one of {FLOOR_MODES}, not {mode!r}")
        p, tol = SleighParameters(), Tolerances()
        parameters = ",".join(repr(float(v)) for v in (p.mass, p.inertia, p.rotor_inertia,
                                                        p.wheel_offset, p.damping,
                                                        tol.rel_tol, tol.abs_tol))
        points_file, out_file = self.folder / "points.bin", self.folder / "out.bin"
        np.asarray(points, dtype="<f8").reshape(-1, 2).tofile(points_file)
        done = subprocess.run([str(self.binary), str(points_file), str(out_file), str(repeats),
                               mode, str(int(row_length)), parameters],
                              capture_output=True, text=True)
        if done.returncode != 0:
            raise HarnessError(f"the C floor failed: {done.stderr.strip()}")
        summary = json.loads(done.stdout)
        rows = np.fromfile(out_file, dtype="<f8").reshape(-1, len(FLOOR_COLUMNS))
        return FloorRun(mode=mode, points=int(summary["points"]), ms=float(summary["median_ms"]),
                        median_periods=float(summary["median_periods"]),
                        mean_periods=float(summary["mean_periods"]),
                        median_rhs_evaluations=float(summary["median_rhs_evaluations"]),
                        mean_rhs_evaluations=float(summary["mean_rhs_evaluations"]), rows=rows)


    def pair_efficiency(self, points: Sequence[tuple[float, float]], row_length: int,
                        mode: str = "warm") -> float | None:
        """This machine's own 2-process efficiency ``t_1 / (2 t_2)`` for the floor: one
        process over ``points``, then two at once over its halves (whole amplitude rows, each
        started warm from its own first point), wall clock around the processes (one pass
        each); None for a grid of one amplitude row.  The harness's 2-worker efficiency is
        read against it: no pool of single-threaded workers does better than the cores it
        shares."""
        from ..fmu.plant import Tolerances
        from ..parameters import SleighParameters

        p, tol = SleighParameters(), Tolerances()
        parameters = ",".join(repr(float(v)) for v in (p.mass, p.inertia, p.rotor_inertia,
                                                        p.wheel_offset, p.damping,
                                                        tol.rel_tol, tol.abs_tol))
        grid = np.asarray(points, dtype="<f8").reshape(-1, 2)
        rows = grid.shape[0] // int(row_length)
        if rows < 2:
            return None
        cut = (rows // 2) * int(row_length)
        parts = {"all": grid, "first": grid[:cut], "second": grid[cut:]}
        for name, part in parts.items():
            part.tofile(self.folder / f"pair_{name}.bin")

        def start(name: str) -> subprocess.Popen:
            return subprocess.Popen([str(self.binary), str(self.folder / f"pair_{name}.bin"),
                                     str(self.folder / f"pair_{name}.out"), "1", mode,
                                     str(int(row_length)), parameters],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)

        def finish(process: subprocess.Popen) -> None:
            _, err = process.communicate()
            if process.returncode != 0:
                raise HarnessError(f"the C floor failed: {err.decode(errors='replace').strip()}")

        began = time.perf_counter()
        finish(start("all"))
        single = time.perf_counter() - began
        began = time.perf_counter()
        pair = [start("first"), start("second")]
        for process in pair:
            finish(process)
        double = time.perf_counter() - began
        return single / (2.0 * double)


def _unpack_sources(fmu_path: Path, folder: Path) -> Path:
    """The ``sources/*.c|h`` of the FMU (checked archive; flat names only) into ``folder``."""
    import re
    import zipfile

    from ..fmu.archive import check_archive

    check_archive(fmu_path, HarnessError, verify=False)
    folder.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu_path) as archive:
        for name in archive.namelist():
            match = re.fullmatch(r"sources/([A-Za-z0-9_]+\.[ch])", name)
            if match:
                (folder / match.group(1)).write_bytes(archive.read(name))
    missing = [n for n in FLOOR_FMU_SOURCES if not (folder / n).is_file()]
    if missing:
        raise HarnessError(f"the FMU {fmu_path} has no sources/{missing[0]}: the C floor of "
                           "`sleigh bench --sweep` is compiled from the FMU's own sources")
    return folder


def _csv_columns(path: Path) -> dict[str, list[str]]:
    import csv

    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {key: [row[key] for row in rows] for key in (rows[0].keys() if rows else ())}


def sweep_against_floor(amplitudes: Sequence[float], omegas: Sequence[float], *,
                        repeats: int = 3, workers: Sequence[int] = (1, 2),
                        fmu_path: str | Path | None = None) -> dict[str, Any]:
    """The harness's whole sweep (:func:`harness.sweeps.run.run_sweep`, CSV and all, pool
    start-up included) on each of ``workers`` against the C floor (:class:`ShootingFloor`,
    from rest and warm) over the same grid, interleaved (harness 1, harness 2, floor rest,
    floor warm, again ``repeats`` times) so they share the machine's load; medians.

    Per row: ms a point, periods a point (the median of the CSV's ``periods`` column / of
    the floor's), RHS evaluations a point (the floor's; None for the harness:
    :data:`HARNESS_RHS_NOTE`), the ratio harness (1 worker) / row; the 2-worker efficiency
    ``t_1 / (2 t_2)``; and the agreement of the harness's CSV with the floor's cycles."""
    from ..sweeps.run import run_sweep
    from ..sweeps.spec import SweepGrid

    if repeats < 2:
        raise HarnessError(f"the sweep bench takes the median of >= 2 repeats, not {repeats}")
    grid = SweepGrid(tuple(float(a) for a in amplitudes), tuple(float(w) for w in omegas))
    points = grid.points
    harness_s: dict[int, list[float]] = {int(n): [] for n in workers}
    floor_ms: dict[str, list[float]] = {mode: [] for mode in FLOOR_MODES}
    floor_runs: dict[str, FloorRun] = {}
    floor_pairs: list[float] = []
    failed: dict[int, int] = {}
    loads = [os.getloadavg()]
    texts: dict[int, str] = {}
    with tempfile.TemporaryDirectory(prefix="sleigh-bench-sweep-") as tmp, \
            ShootingFloor(fmu_path) as floor:
        for r in range(repeats):
            for n in harness_s:
                path = Path(tmp) / f"sweep_{n}_{r}.csv"
                result = run_sweep(grid, path, workers=n, fmu_path=fmu_path, progress=False)
                harness_s[n].append(result.wall_time)
                failed[n] = result.failed
                texts[n] = path.read_text()
                if r == 0 and n == min(harness_s):
                    columns = _csv_columns(path)
            for mode in FLOOR_MODES:
                floor_runs[mode] = floor.run(points, len(grid.omegas), mode)
                floor_ms[mode].append(floor_runs[mode].ms)
            pair = floor.pair_efficiency(points, len(grid.omegas)) if len(harness_s) > 1 else None
            if pair is not None:
                floor_pairs.append(pair)
            loads.append(os.getloadavg())
    size = grid.size
    periods = [int(v) for v in columns["periods"]]
    harness_rows = []
    for n, samples in harness_s.items():
        wall = statistics.median(samples)
        harness_rows.append({"workers": n, "wall_s": wall, "ms": wall / size * 1e3,
                             "samples_s": samples, "median_periods": statistics.median(periods),
                             "max_periods": max(periods), "rhs_evaluations": None,
                             "failed": failed[n]})
    t1 = harness_rows[0]["ms"]
    floors = {}
    for mode, run in floor_runs.items():
        ms = statistics.median(floor_ms[mode])
        floors[mode] = {"ms": ms, "samples_ms": floor_ms[mode],
                        "median_periods": run.median_periods, "mean_periods": run.mean_periods,
                        "max_periods": float(run.rows[:, 6].max()),
                        "median_rhs_evaluations": run.median_rhs_evaluations,
                        "mean_rhs_evaluations": run.mean_rhs_evaluations,
                        "converged": int(run.rows[:, 0].sum()), "ratio": t1 / ms}
    best = min(floors, key=lambda m: floors[m]["ms"])
    efficiency = None
    by_workers = {row["workers"]: row for row in harness_rows}
    if 1 in by_workers and 2 in by_workers:
        efficiency = by_workers[1]["wall_s"] / (2.0 * by_workers[2]["wall_s"])
    # the harness's cycles against the floor's (from rest: the same branch as the harness)
    rest = floor_runs["rest"].rows
    harness_ok = np.array([v.strip().lower() in ("1", "true") for v in columns["converged"]])
    both = harness_ok & (rest[:, 0] == 1.0)
    u0 = np.array([float(v) for v in columns["u0"]])
    vnet = np.array([float(v) for v in columns["vnet"]])
    warm = floor_runs["warm"].rows
    scale = np.maximum(np.abs(rest[:, 1:3]).max(axis=1), 1e-300)
    same = (rest[:, 0] == 1.0) & (warm[:, 0] == 1.0)
    return {"points": size, "repeats": repeats,
            "grid": {"amplitudes": [min(grid.amplitudes), max(grid.amplitudes),
                                    len(grid.amplitudes)],
                     "omegas": [min(grid.omegas), max(grid.omegas), len(grid.omegas)]},
            "harness": harness_rows, "harness_rhs_note": HARNESS_RHS_NOTE,
            "floor": floors, "best_floor": best, "ratio": t1 / floors[best]["ms"],
            "efficiency": efficiency,
            "floor_pair_efficiency": statistics.median(floor_pairs) if floor_pairs else None,
            "identical_csv": len(set(texts.values())) == 1,
            "converged_mismatch": int(np.sum(harness_ok != (rest[:, 0] == 1.0))),
            "max_abs_u0_difference": float(np.max(np.abs(u0[both] - rest[both, 3]), initial=0.0)),
            "max_abs_vnet_difference": float(np.max(np.abs(vnet[both] - rest[both, 5]),
                                                    initial=0.0)),
            "max_rel_warm_rest_difference": float(np.max(
                np.abs(warm[same, 1:3] - rest[same, 1:3]).max(axis=1) / scale[same],
                initial=0.0)),
            "targets": {"ratio": TARGET_FLOOR_RATIO, "median_periods": TARGET_MEDIAN_PERIODS,
                        "efficiency": TARGET_EFFICIENCY},
            "load_average": loads}


def sweep_floor_table(result: dict[str, Any]) -> list[str]:
    """Lines for ``sleigh bench``: the whole grid, harness vs the C floor, per point."""
    a, w = result["grid"]["amplitudes"], result["grid"]["omegas"]
    load = ", ".join(f"{v[0]:.2f}" for v in result["load_average"])
    lines = [f"sweep of the grid: A = {a[0]:g}:{a[1]:g}:{a[2]}, Omega = "
             f"{w[0]:g}:{w[1]:g}:{w[2]} ({result['points']} points), median of "
             f"{result['repeats']} interleaved runs, load average {load}",
             f"  {'per point':<36}{'ms':>9}{'periods':>9}{'RHS evals':>11}{'harness 1w / row':>18}"]
    t1 = result["harness"][0]["ms"]
    for row in result["harness"]:
        lines.append(f"  {'harness run_sweep, %d worker%s' % (row['workers'], 's' * (row['workers'] > 1)):<36}"
                     f"{row['ms']:9.3f}{row['median_periods']:9g}{'n/a':>11}{t1 / row['ms']:18.2f}")
    names = {"rest": "C floor, from rest", "warm": "C floor, warm neighbour"}
    for mode, row in result["floor"].items():
        lines.append(f"  {names[mode]:<36}{row['ms']:9.3f}{row['median_periods']:9g}"
                     f"{row['median_rhs_evaluations']:11.0f}{row['ratio']:18.2f}")
    targets = result["targets"]
    periods = result["harness"][0]["median_periods"]
    lines += [f"  {'ratio harness 1 worker / best floor':<36}{result['ratio']:9.2f}"
              f"{_met(result['ratio'] <= targets['ratio'])} (target <= {targets['ratio']:g}, "
              f"best: {result['best_floor']})",
              f"  {'harness median periods a point':<36}{periods:9g}"
              f"{_met(periods <= targets['median_periods'])} (target <= "
              f"{targets['median_periods']})"]
    if result["efficiency"] is not None:
        lines.append(f"  {'2-worker efficiency t1 / (2 t2)':<36}{result['efficiency']:9.0%}"
                     f"{_met(result['efficiency'] >= targets['efficiency'])} (target >= "
                     f"{targets['efficiency']:.0%})")
    if result.get("floor_pair_efficiency") is not None:
        lines.append(f"  {'  the C floor in 2 processes (control)':<36}"
                     f"{result['floor_pair_efficiency']:9.0%}  (this machine's own, the same "
                     "t1 / (2 t2): the cores' share, not the harness)")
    lines += [f"  {'max |u0|, |v_net| harness - floor':<36}{result['max_abs_u0_difference']:9.1e}, "
              f"{result['max_abs_vnet_difference']:.1e} m/s; converged mismatch "
              f"{result['converged_mismatch']}; CSVs identical across workers: "
              f"{result['identical_csv']}",
              f"  RHS evals: per point, of whichever system is integrated; harness n/a: "
              f"{result['harness_rhs_note']}"]
    return lines
