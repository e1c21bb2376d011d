"""Execution back-ends of a sweep: in this process or a local process pool (a Dask cluster:
:mod:`harness.sweeps.cluster`).  Each yields lists of rows as they finish, with a bounded
window of tasks in flight (one task per warm block of the grid, :func:`~harness.sweeps.blocks.warm_tasks`); a
worker keeps one FMU instance per thread and resets it per point.

The FMU travels as an :class:`FmuSource`: its sha256 and either a path (the local pool:
the same machine) or its bytes (Dask: the workers need no shared path).  A worker checks
the sha256 before it opens the FMU, so every row of a sweep comes from the same FMU.

Local pool workers die with the sweep (:mod:`harness.workers`): they ignore SIGINT (the
sweep stops them), leave on SIGTERM or when the sweep process is gone, and an interrupted
or failed pool is killed, never joined, so that Ctrl-C or SIGTERM ends the sweep at once.
"""
from __future__ import annotations

import atexit
import functools
import multiprocessing.util
import os
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence


from ..analysis.limit_cycle import find_limit_cycle
from ..errors import HarnessError, SweepError
from ..fmu.plant import Plant, open_plant
from ..workers import IN_FLIGHT_PER_WORKER, WATCHDOG_INTERVAL, default_workers, run_pool
from .blocks import Neighbours, WarmTask
from .rows import SweepRow
from .storage import fmu_sha256

__all__ = ["compute_point", "compute_chunk", "default_workers", "FmuSource", "WATCHDOG_INTERVAL",
           "IN_FLIGHT_PER_WORKER"]


@dataclass(frozen=True)
class FmuSource:
    """The sweep's FMU as workers receive it: ``sha256`` and a ``path`` or its ``data``."""

    sha256: str
    path: str | None = None
    data: bytes | None = None

    @classmethod
    def from_path(cls, path: str | Path, ship: bool = False) -> "FmuSource":
        data = Path(path).read_bytes()
        return cls(sha256=fmu_sha256(data), path=None if ship else str(path),
                   data=data if ship else None)


def compute_point(plant: Plant, amplitude: float, forcing_frequency: float,
                  neighbours: Neighbours | None = None) -> SweepRow:
    """The limit cycle reached from rest at one grid point (the FMU ``plant`` is reset),
    Newton warm-started from ``neighbours`` where they hold a cycle on its grid line (the
    same fixed point to the shooting tolerance; see ``find_limit_cycle``'s ``guess``)."""
    guess = None if neighbours is None else neighbours.guess(amplitude, forcing_frequency)
    cycle = find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False, guess=guess)
    if neighbours is not None:
        neighbours.add(cycle)
    return SweepRow.from_cycle(cycle)


def _worker_name() -> str:
    try:
        from distributed import get_worker

        worker = get_worker()
        return f"Dask worker {worker.name} ({worker.address})"
    except (ImportError, ValueError):
        return f"worker process {os.getpid()}"


def open_source(source: FmuSource) -> Plant:
    """The FMU of ``source`` as a plant, after checking its sha256 (SweepError otherwise)."""
    if source.data is not None:
        data = source.data
    else:
        try:
            data = Path(source.path).read_bytes()
        except OSError as exc:
            raise SweepError(f"cannot read the FMU {source.path}: {exc.strerror or exc}") from None
    found = fmu_sha256(data)
    if found != source.sha256:
        where = "the FMU bytes received" if source.path is None else f"the FMU {source.path}"
        raise SweepError(f"{where} have sha256 {found[:12]}..., not the sweep's "
                         f"{source.sha256[:12]}... (changed during the sweep?)")
    if source.path is not None:
        return open_plant(source.path)
    fd, name = tempfile.mkstemp(prefix="sleigh-shipped-", suffix=".fmu")
    try:
        with os.fdopen(fd, "wb") as stream:
            stream.write(data)
        return open_plant(name)  # unpacked into its own folder: the copy can go at once
    finally:
        os.unlink(name)


@functools.lru_cache(maxsize=None)
def _thread_plant(source: FmuSource, thread_id: int) -> Plant:
    """One FMU instance per worker process and thread, instantiated once and reset per point.

    Closed (its unpacked FMU removed) when the worker process exits, whether it ends
    through multiprocessing (which skips atexit) or normally.
    """
    del thread_id  # part of the cache key only
    plant = open_source(source)
    atexit.register(plant.close)
    multiprocessing.util.Finalize(plant, plant.close, exitpriority=10)
    return plant


def compute_chunk(source: FmuSource, points: Sequence[tuple[float, float]],
                  keep: Sequence[bool] | None = None) -> list[SweepRow]:
    """Worker task: rows of ``points`` (those ``keep`` marks, default all), solved in order,
    each warm-started from the points before it in the task, with this worker's cached FMU
    instance.  A failure names the worker (Dask name and address, or pid)."""
    try:
        plant = _thread_plant(source, threading.get_ident())
        neighbours = Neighbours()  # per task: its rows do not depend on the worker's history
        rows = [compute_point(plant, a, w, neighbours) for a, w in points]
        return rows if keep is None else [row for row, wanted in zip(rows, keep) if wanted]
    except HarnessError as exc:
        raise SweepError(f"{_worker_name()}: {exc}") from None
    except OSError as exc:  # e.g. no room for the FMU in the worker's temporary directory
        where = f" {exc.filename}" if exc.filename else ""
        raise SweepError(f"{_worker_name()}: cannot open the FMU:{where} "
                         f"{exc.strerror or exc}") from None


def _run_serial(tasks: Iterator[WarmTask], source: FmuSource) -> Iterator[list[SweepRow]]:
    with open_source(source) as plant:
        for task in tasks:
            neighbours = Neighbours()
            for (a, w), wanted in zip(task.points, task.keep):
                row = compute_point(plant, a, w, neighbours)
                if wanted:
                    yield [row]


def _run_pool(tasks: Iterator[WarmTask], source: FmuSource,
              workers: int) -> Iterator[list[SweepRow]]:
    """The rows of each task from a local pool (:func:`harness.workers.run_pool`), as the
    tasks finish."""
    arguments = ((source, task.points, task.keep) for task in tasks)
    for _, rows in run_pool(compute_chunk, arguments, workers, preload=["harness.sweeps"],
                            broken=lambda: SweepError("a worker process of the pool died "
                                                      "(killed, or out of memory?)")):
        yield rows

