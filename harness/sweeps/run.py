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

CSV: columns :data:`CSV_COLUMNS`, floats written with ``repr`` (exact round trip), in
grid order (amplitude-major), so a resumed sweep's file equals an uninterrupted one byte
for byte.  Nothing existing is lost (:mod:`harness.sweeps.storage`): a lock allows one
sweep per CSV, rows go to a journal as they finish, and the CSV and its provenance
sidecar are replaced atomically (on success, failure or interrupt alike); an existing
CSV is replaced only with ``overwrite=True`` and continued only with ``resume=True``,
after its provenance (FMU sha256, parameters, tolerances, grid, version) is checked.
No row is held in memory: the grid-order CSV is copied from the CSV continued and the
journal (:mod:`harness.sweeps.merge`), so memory stays flat in the grid size.
"""
from __future__ import annotations

import contextlib
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .. import defaults, validation
from ..errors import SweepError, reports_os_errors
from ..interrupts import raise_pending
from .backends import _run_pool, _run_serial, default_workers
from .blocks import warm_block_count, warm_tasks
from .cluster import _check_address, _connect, _run_dask
from . import storage
from .backends import FmuSource
from .merge import RowIndex
from .rows import SweepRow, read_rows
from .spec import SweepGrid

__all__ = ["SweepResult", "run_sweep", "sweep_provenance", "PROGRESS_DELAY"]

#: Seconds a sweep runs before its progress bar appears.
PROGRESS_DELAY = 1.0


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: a summary, and its rows read from its CSV on demand.

    Attributes:
        grid: the grid; csv_path: the CSV written (grid order); computed: points computed
        by this run; resumed: points taken from the CSV and journal; wall_time: seconds for
        this run (including pool start-up); failed: points whose shooting failed.
    """

    grid: SweepGrid
    csv_path: Path
    computed: int
    resumed: int
    wall_time: float
    failed: int

    @property
    def rows(self) -> tuple[SweepRow, ...]:
        """Every row, in grid order (read from the CSV: a large grid's rows fill memory)."""
        return tuple(read_rows(self.csv_path))

    def column(self, name: str) -> np.ndarray:
        """A column as an array, shape ``(len(amplitudes), len(omegas))``."""
        values = np.array([float(getattr(row, name)) for row in read_rows(self.csv_path)])
        return values.reshape(len(self.grid.amplitudes), len(self.grid.omegas))

    def summary(self) -> dict:
        n = self.grid.size
        return {"points": n, "computed": self.computed, "resumed": self.resumed,
                "converged": n - self.failed, "failed": self.failed,
                "csv": str(self.csv_path), "wall_time_s": self.wall_time,
                "points_per_second": self.computed / self.wall_time if self.wall_time > 0 else None}


def _index_existing(csv_path: Path, record: dict, index: RowIndex) -> None:
    """Index the rows of the CSV and of a killed sweep's journal, checked against ``record``."""
    if csv_path.exists() and csv_path.stat().st_size > 0:
        found = storage.read_provenance(storage.provenance_path(csv_path))
        storage.check_provenance(record, found, csv_path)
        index.read_csv(csv_path, storage.row_digests(found, index.grid.size, csv_path))
    journal = storage.journal_path(csv_path)
    if journal.exists():
        index.read_journal(journal, record)


def sweep_provenance(grid: SweepGrid, fmu_sha: str, fmi_version: str) -> dict:
    """The provenance record of a sweep of ``grid`` with the FMU of sha256 ``fmu_sha``
    (today's parameters, tolerances and shooting settings; :func:`storage.provenance`)."""
    from ..analysis import limit_cycle
    from ..fmu.plant import SleighParameters, Tolerances

    return storage.provenance(
        grid, fmu_sha=fmu_sha, fmi_version=fmi_version, parameters=SleighParameters(),
        tolerances=Tolerances(),
        shooting={"tolerance": limit_cycle.DEFAULT_TOLERANCE,
                  "transient_periods": limit_cycle.DEFAULT_TRANSIENT_PERIODS,
                  "samples_per_period": limit_cycle.DEFAULT_SAMPLES_PER_PERIOD})


@reports_os_errors
def run_sweep(grid: SweepGrid, csv_path: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, overwrite: bool = False,
              fmu_path: str | Path | None = None, progress: bool = True,
              scheduler_timeout: float = defaults.SCHEDULER_TIMEOUT,
              worker_timeout: float = defaults.WORKER_TIMEOUT,
              on_rows: Callable[[list[SweepRow]], None] | None = None) -> SweepResult:
    """Compute every grid point's limit cycle and write ``csv_path``.

    Args:
        grid: the ``A x Omega`` grid.
        csv_path: the CSV to write (with ``csv_path.provenance.json``; see the module notes).
        workers: processes of the local pool (default: all cores; 1 runs in this process).
        scheduler: a Dask scheduler address (``tcp://HOST:PORT``); overrides ``workers``.
            The FMU's bytes are sent to the workers (no shared path needed).
        resume: keep the rows already in ``csv_path`` (and in the journal of a killed sweep)
            and compute only the missing points; refused if their provenance differs.
        overwrite: replace an existing ``csv_path`` (only once this run ends).
        fmu_path: the FMU (default: the packaged one, or ``$SLEIGH_FMU``).
        progress: a tqdm bar on standard error (shown once the sweep has run 1 s, and only
            when standard error is a terminal).
        scheduler_timeout: seconds to wait for the scheduler.
        worker_timeout: seconds a Dask sweep waits while the cluster has no worker.
        on_rows: called with each batch of finished rows (after they are written).

    Raises:
        SweepError: bad workers, an unreachable scheduler or a cluster without workers, a
            CSV that exists (without resume/overwrite), is not a sweep's, has other
            provenance, a duplicate or a non-finite converged row, or a folder in use by
            another sweep.  The rows finished before any failure or interrupt are saved.
    """
    from ..fmu.plant import _fmi_version, default_fmu_path

    start = time.perf_counter()
    csv_path = Path(csv_path)
    if scheduler is not None:
        _check_address(scheduler)  # before any file or folder is made
    if resume and overwrite:
        raise SweepError("resume and overwrite exclude each other")
    n_workers = (default_workers() if workers is None
                 else validation.integer(workers, "workers", SweepError))
    if n_workers > defaults.MAX_WORKERS:
        raise SweepError(f"workers must be <= {defaults.MAX_WORKERS}, got {workers!r}")
    worker_timeout = validation.positive(worker_timeout, "worker_timeout", SweepError, " s")
    fmu = Path(fmu_path).resolve() if fmu_path is not None else default_fmu_path()
    if not fmu.is_file():
        raise SweepError(f"FMU not found: {fmu}")
    fmi_version, _ = _fmi_version(fmu)
    source = FmuSource.from_path(fmu, ship=scheduler is not None)
    record = sweep_provenance(grid, source.sha256, fmi_version)
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    journal_file = storage.journal_path(csv_path)
    with storage.SweepLock(csv_path):
        exists = (csv_path.exists() and csv_path.stat().st_size > 0) or journal_file.exists()
        index = RowIndex(grid)
        if resume:
            _index_existing(csv_path, record, index)
        elif exists and not overwrite:
            raise SweepError(f"{csv_path} exists; pass --resume to continue it or --overwrite "
                             "to replace it")
        resumed = index.count
        missing = grid.subset(index.missing())
        computed = 0
        failed = index.failed
        if missing:
            # Connect before touching any file, so an unreachable scheduler changes nothing.
            client = _connect(scheduler, scheduler_timeout) if scheduler is not None else None
            # Closed explicitly on every exit (a Client left to the collector prints a
            # traceback at exit); _run_dask closes it too, once it has run.
            with contextlib.closing(client) if client is not None else contextlib.nullcontext():
                journal = storage.Journal(journal_file, record, fresh=not resume)
                # A fresh sweep that ends normally writes its CSV from the rows' places as it
                # journalled them (no reading the journal back); any other from the files.
                live = None if resume else RowIndex(grid)
                finished = False
                try:
                    # made one at a time; a local pool takes them last to first (cheapest last)
                    pooled = client is None and n_workers > 1
                    tasks = warm_tasks(grid, index.missing(), reverse=pooled)
                    blocks = warm_block_count(grid, index.missing())
                    if client is not None:
                        batches = _run_dask(tasks, source, client, worker_timeout, len(missing))
                    elif n_workers == 1 or blocks == 1:
                        batches = _run_serial(tasks, source)
                    else:
                        batches = _run_pool(tasks, source, min(n_workers, blocks))
                    from tqdm import tqdm

                    show = progress and sys.stderr.isatty()
                    with tqdm(total=len(missing), file=sys.stderr, delay=PROGRESS_DELAY, unit="pt",
                              disable=not show, desc="sweep", leave=False) as bar, \
                            contextlib.closing(batches):
                        for batch in batches:
                            # Counted before it is journalled: an interrupt between the two must
                            # not leave rows in the journal while the save below thinks there is
                            # nothing to save (it would then remove the journal and lose them).
                            computed += len(batch)
                            placed = journal.append(batch)
                            if live is not None:
                                live.add_written(journal_file, batch, placed)
                            bar.update(len(batch))
                            if on_rows is not None:
                                on_rows(batch)
                            raise_pending()  # a Ctrl-C a finaliser swallowed: stop here
                    finished = True
                finally:
                    # Saved on success, failure and interrupt alike, from the files (the journal
                    # holds every counted row: see Journal.close) or, a fresh sweep that ended
                    # normally, from where it wrote them; a run that computed nothing leaves the
                    # existing files as they were.
                    journal.close()
                    if computed or (resume and resumed):
                        failed = _save(csv_path, grid, record, resume,
                                       live if finished else None)
                        journal.remove()
                    elif not resume:
                        journal.remove()  # a fresh journal that holds no row
        elif resume and (journal_file.exists() or not index.complete_csv()):
            failed = _save(csv_path, grid, record, resume)
            journal_file.unlink(missing_ok=True)
    return SweepResult(grid=grid, csv_path=csv_path, computed=computed, resumed=resumed,
                       wall_time=time.perf_counter() - start, failed=failed)


def _save(csv_path: Path, grid: SweepGrid, record: dict, with_csv: bool,
          live: RowIndex | None = None) -> int:
    """The CSV (grid order: the rows of the journal and, when ``with_csv``, of the CSV
    continued) and its provenance with the rows' digests, each written to a temporary file
    and renamed (the provenance first); returns the number of failed points.  ``live``: the
    index of a fresh sweep's rows as it journalled them, in place of reading the journal."""
    if live is not None:
        index = live
    else:
        index = RowIndex(grid)
        if with_csv and csv_path.exists():
            index.read_csv(csv_path)
        journal = storage.journal_path(csv_path)
        if journal.exists():
            index.read_journal(journal)

    def write_provenance(digests: np.ndarray) -> None:
        # Before the CSV is renamed: a kill between the two renames leaves digests of a
        # superset of the CSV's rows, which --resume accepts.
        storage.write_atomically(storage.provenance_path(csv_path), json.dumps(
            storage.with_row_digests(record, digests), indent=1, sort_keys=True) + "\n")

    index.write_csv(csv_path, before_replace=write_provenance)
    return index.failed
