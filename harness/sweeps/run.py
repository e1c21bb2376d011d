"""Sweeps of the exact limit cycle over the forcing (paper Section 7, Figs. 9-12).

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Section 7.  SI units: ``A`` [N m],
``Omega`` [rad/s], ``u0`` and ``vnet`` [m/s], ``C_u`` [m/s], ``C_w`` [rad/s].

Every grid point is :func:`harness.limit_cycle.find_limit_cycle` -- the cycle reached
from rest, found by Newton shooting on the period-T map through the FMU -- so a point
costs milliseconds and is a pure function of ``(A, Omega)``: the same value whichever
worker, process pool or Dask cluster computes it.  ``vnet`` in the CSV is the *signed*
net speed (displacement over one period projected on the period-mean heading, over
``T``), which changes sign where the path closes.  A point whose shooting fails is
written with ``converged=false`` and NaN measures.

CSV: columns :data:`CSV_COLUMNS`, floats written with ``repr`` (exact round trip), rows
appended as they finish and finally rewritten in grid order (amplitude-major), so a
resumed sweep's file equals an uninterrupted one byte for byte.
"""
from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .. import defaults, validation
from ..errors import SweepError, reports_os_errors
from .backends import _connect, _run_dask, _run_pool, _run_serial, default_workers
from .rows import CSV_HEADER, SweepRow, read_rows
from .spec import SweepGrid

__all__ = ["SweepResult", "run_sweep", "PROGRESS_DELAY"]

#: Seconds a sweep runs before its progress bar appears.
PROGRESS_DELAY = 1.0


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: rows in grid order and a summary.

    Attributes:
        grid: the grid; rows: one per grid point, grid order; csv_path: the CSV written;
        computed: points computed by this run; resumed: points taken from the CSV;
        wall_time: seconds for this run (including pool start-up).
    """

    grid: SweepGrid
    rows: tuple[SweepRow, ...]
    csv_path: Path
    computed: int
    resumed: int
    wall_time: float

    @property
    def failed(self) -> int:
        return sum(not row.converged for row in self.rows)

    def column(self, name: str) -> np.ndarray:
        """A column as an array, shape ``(len(amplitudes), len(omegas))``."""
        values = np.array([float(getattr(row, name)) for row in self.rows])
        return values.reshape(len(self.grid.amplitudes), len(self.grid.omegas))

    def summary(self) -> dict:
        n = self.grid.size
        return {"points": n, "computed": self.computed, "resumed": self.resumed,
                "converged": n - self.failed, "failed": self.failed,
                "csv": str(self.csv_path), "wall_time_s": self.wall_time,
                "points_per_second": self.computed / self.wall_time if self.wall_time > 0 else None}


def _write_sorted(csv_path: Path, grid: SweepGrid, rows: dict[tuple[float, float], SweepRow]) -> None:
    temporary = csv_path.with_name(csv_path.name + ".tmp")
    with open(temporary, "w") as stream:
        stream.write(CSV_HEADER)
        for point in grid.points:
            stream.write(rows[point].csv_line())
    os.replace(temporary, csv_path)


@reports_os_errors
def run_sweep(grid: SweepGrid, csv_path: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False,
              fmu_path: str | Path | None = None, progress: bool = True,
              scheduler_timeout: float = defaults.SCHEDULER_TIMEOUT,
              on_rows: Callable[[list[SweepRow]], None] | None = None) -> SweepResult:
    """Compute every grid point's limit cycle and write ``csv_path``.

    Args:
        grid: the ``A x Omega`` grid.
        csv_path: the CSV to write (rows appended as they finish, then rewritten in grid order).
        workers: processes of the local pool (default: all cores; 1 runs in this process).
        scheduler: a Dask scheduler address (``tcp://HOST:PORT``); overrides ``workers``.
        resume: keep the rows already in ``csv_path`` and compute only the missing points.
        fmu_path: the FMU (default dist/ChaplyginSleigh.fmu); it must be readable by the
            workers at the same path.
        progress: a tqdm bar on standard error (shown once the sweep has run 1 s).
        scheduler_timeout: seconds to wait for the scheduler.
        on_rows: called with each batch of finished rows (after they are written).

    Raises:
        SweepError: bad workers, an unreachable scheduler, a CSV that is not a sweep's.
    """
    start = time.perf_counter()
    csv_path = Path(csv_path)
    n_workers = (default_workers() if workers is None
                 else validation.integer(workers, "workers", SweepError))
    fmu = None if fmu_path is None else str(Path(fmu_path).resolve())
    if fmu is not None and not Path(fmu).is_file():
        raise SweepError(f"FMU not found: {fmu}")
    wanted = set(grid.points)
    done: dict[tuple[float, float], SweepRow] = {}
    if resume and csv_path.exists():
        for row in read_rows(csv_path):
            if row.key in wanted:
                done[row.key] = row
    resumed = len(done)
    missing = [p for p in grid.points if p not in done]
    # Connect before touching the CSV, so an unreachable scheduler loses nothing.
    client = _connect(scheduler, scheduler_timeout) if scheduler is not None and missing else None
    try:
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        # Start the file afresh with the rows kept, then append as rows finish.
        with open(csv_path, "w") as stream:
            stream.write(CSV_HEADER)
            for point in grid.points:
                if point in done:
                    stream.write(done[point].csv_line())
            stream.flush()
            if missing:
                if client is not None:
                    batches = _run_dask(missing, fmu, client)
                elif n_workers == 1 or len(missing) == 1:
                    batches = _run_serial(missing, fmu)
                else:
                    batches = _run_pool(missing, fmu, min(n_workers, len(missing)))
                from tqdm import tqdm

                with tqdm(total=len(missing), file=sys.stderr, delay=PROGRESS_DELAY, unit="pt",
                          disable=not progress, desc="sweep", leave=False) as bar, \
                        contextlib.closing(batches):
                    for batch in batches:
                        for row in batch:
                            done[row.key] = row
                            stream.write(row.csv_line())
                        stream.flush()
                        bar.update(len(batch))
                        if on_rows is not None:
                            on_rows(batch)
    finally:
        if client is not None:
            client.close()
    _write_sorted(csv_path, grid, done)
    rows = tuple(done[p] for p in grid.points)
    return SweepResult(grid=grid, rows=rows, csv_path=csv_path, computed=len(missing),
                       resumed=resumed, wall_time=time.perf_counter() - start)
