"""Execution back-ends of a sweep: in this process, a local process pool, or a Dask cluster.
Each yields lists of rows as they finish; a worker keeps one FMU instance per thread and
resets it per point."""
from __future__ import annotations

import atexit
import concurrent.futures
import functools
import math
import multiprocessing
import multiprocessing.util
import os
import threading
from typing import Iterator, Sequence

from ..analysis.limit_cycle import find_limit_cycle
from ..errors import SweepError
from ..fmu.plant import Plant, open_plant
from .rows import SweepRow

__all__ = ["compute_point", "compute_chunk", "default_workers", "MAX_CHUNK", "TASKS_PER_WORKER"]

#: Largest number of points sent to a worker in one task.
MAX_CHUNK = 32
#: Target number of tasks per worker (for load balance and streaming of rows).
TASKS_PER_WORKER = 16


def compute_point(plant: Plant, amplitude: float, forcing_frequency: float) -> SweepRow:
    """The limit cycle reached from rest at one grid point (the FMU ``plant`` is reset)."""
    return SweepRow.from_cycle(find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False))


@functools.lru_cache(maxsize=None)
def _thread_plant(fmu_path: str | None, thread_id: int) -> Plant:
    """One FMU instance per worker process and thread, instantiated once and reset per point.

    Closed (its unpacked FMU removed) when the worker process exits, whether it ends
    through multiprocessing (which skips atexit) or normally.
    """
    del thread_id  # part of the cache key only
    plant = open_plant(fmu_path)
    atexit.register(plant.close)
    multiprocessing.util.Finalize(plant, plant.close, exitpriority=10)
    return plant


def compute_chunk(fmu_path: str | None, points: Sequence[tuple[float, float]]) -> list[SweepRow]:
    """Worker task: rows of ``points`` with this worker's cached FMU instance."""
    plant = _thread_plant(fmu_path, threading.get_ident())
    return [compute_point(plant, a, w) for a, w in points]


def _chunks(points: Sequence[tuple[float, float]], workers: int) -> list[tuple[tuple[float, float], ...]]:
    size = max(1, min(MAX_CHUNK, math.ceil(len(points) / max(1, workers * TASKS_PER_WORKER))))
    return [tuple(points[i:i + size]) for i in range(0, len(points), size)]


def _run_serial(points: Sequence[tuple[float, float]], fmu_path: str | None) -> Iterator[list[SweepRow]]:
    with open_plant(fmu_path) as plant:
        for a, w in points:
            yield [compute_point(plant, a, w)]


def _run_pool(points: Sequence[tuple[float, float]], fmu_path: str | None,
              workers: int) -> Iterator[list[SweepRow]]:
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["harness.sweeps"])
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = [pool.submit(compute_chunk, fmu_path, chunk) for chunk in _chunks(points, workers)]
        try:
            for future in concurrent.futures.as_completed(futures):
                yield future.result()
        finally:
            for future in futures:
                future.cancel()


def _connect(scheduler: str, timeout: float):
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a dependency of the project
        raise SweepError("--scheduler needs the 'distributed' package (pip install distributed)") from None
    try:
        return Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SweepError(f"cannot reach the scheduler {scheduler!r}: {message}") from None


def _run_dask(points: Sequence[tuple[float, float]], fmu_path: str | None,
              client) -> Iterator[list[SweepRow]]:
    from distributed import as_completed

    try:
        workers = max(1, sum(client.nthreads().values()))
        futures = [client.submit(compute_chunk, fmu_path, chunk, pure=False)
                   for chunk in _chunks(points, workers)]
        try:
            for future in as_completed(futures, loop=client.loop):
                yield future.result()
        finally:
            client.cancel(futures)
    finally:
        client.close()


def default_workers() -> int:
    """All cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
