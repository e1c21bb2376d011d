"""Execution back-ends of a sweep: in this process or a local process pool (a Dask cluster:
:mod:`harness.sweeps.cluster`).  Each yields lists of rows as they finish, with a bounded
window of tasks in flight (one task per warm block of the grid, :func:`warm_tasks`); a
worker keeps one FMU instance per thread and resets it per point.

The FMU travels as an :class:`FmuSource`: its sha256 and either a path (the local pool:
the same machine) or its bytes (Dask: the workers need no shared path).  A worker checks
the sha256 before it opens the FMU, so every row of a sweep comes from the same FMU.

Local pool workers die with the sweep: they ignore SIGINT (the sweep stops them), ask the
kernel for SIGKILL when their parent (the forkserver) dies, and a watchdog thread ends a
worker whose sweep process is gone.  An interrupted or failed pool is killed, never
joined, so that Ctrl-C or SIGTERM ends the sweep at once.
"""
from __future__ import annotations

import atexit
import collections
import concurrent.futures
import ctypes
import functools
import itertools
import multiprocessing
import multiprocessing.util
import os
import signal
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from ..analysis.limit_cycle import LimitCycle, extrapolated_guess, find_limit_cycle
from ..errors import HarnessError, SweepError
from ..fmu.plant import (Plant, _pid_alive, open_plant, remove_stale_unpacked,
                         remove_unpacked_fmus)
from .rows import SweepRow
from .storage import fmu_sha256

__all__ = ["compute_point", "compute_chunk", "Neighbours", "WarmTask", "warm_tasks", "warm_block_count",
           "WARM_BLOCK",
           "default_workers", "FmuSource", "WATCHDOG_INTERVAL"]

#: Tasks queued or running per worker at any time (the rest are made as tasks finish).
IN_FLIGHT_PER_WORKER = 4
#: Consecutive points (in the grid's serpentine order) of one warm block: its first point is
#: shot from rest, each next one warm-started from the block's points before it; one task each.
WARM_BLOCK = 32
#: Converged cycles a task remembers as warm starts for its next points (all of its block).
NEIGHBOUR_MEMORY = WARM_BLOCK
#: Seconds between a pool worker's checks that its sweep process is alive.
WATCHDOG_INTERVAL = 0.5
#: Seconds an interrupted sweep gives its workers to leave after SIGTERM, before SIGKILL.
POOL_STOP_TIMEOUT = 1.0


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


class Neighbours:
    """The converged cycles a worker solved last, as warm starts for the next points.

    A point's guess comes from the remembered cycles on its grid line (the same ``A`` or the
    same ``Omega``): the nearest one, linearly extrapolated with the next nearest on that
    line (:func:`~harness.analysis.limit_cycle.extrapolated_guess`); the line whose nearest
    cycle is closer (relative to the parameter) wins.  No cycle on either line: no guess
    (the path from rest).  The guesses depend only on the points solved before in the same
    stream (a chunk, or a serial sweep), so a sweep's rows do not depend on scheduling.
    """

    def __init__(self, memory: int = NEIGHBOUR_MEMORY) -> None:
        self._cycles: collections.deque[LimitCycle] = collections.deque(maxlen=memory)

    def add(self, cycle: LimitCycle) -> None:
        if cycle.converged and cycle.initial_state != (0.0, 0.0):
            self._cycles.append(cycle)

    def guess(self, amplitude: float, forcing_frequency: float) -> LimitCycle | None:
        best: tuple[float, LimitCycle, LimitCycle | None] | None = None
        for same, value, of in ((lambda c: c.amplitude == amplitude, forcing_frequency,
                                 lambda c: c.forcing_frequency),
                                (lambda c: c.forcing_frequency == forcing_frequency, amplitude,
                                 lambda c: c.amplitude)):
            line = sorted((c for c in self._cycles if same(c)), key=lambda c: abs(of(c) - value))
            if not line:
                continue
            distance = abs(of(line[0]) - value) / max(abs(value), abs(of(line[0])), 1e-300)
            if best is None or distance < best[0]:
                best = (distance, line[0], line[1] if len(line) > 1 else None)
        if best is None:
            return None
        return extrapolated_guess(best[1], best[2], amplitude, forcing_frequency)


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


@dataclass(frozen=True)
class WarmTask:
    """One task of a sweep: the points of one warm block of the grid (``WARM_BLOCK``
    consecutive points of its serpentine order), from the block's first point to its last
    point still to compute, solved in that order, each warm-started from the ones before
    it (:class:`Neighbours`); ``keep`` marks the points whose rows are wanted (the others
    are only the warm chain of a resumed sweep's block)."""

    points: tuple[tuple[float, float], ...]
    keep: tuple[bool, ...]

    @property
    def count(self) -> int:
        return sum(self.keep)


def _serpentine(grid, indices) -> np.ndarray:
    """The positions of grid indices ``indices`` in the serpentine order: the amplitude-major
    rows, every other one reversed, so that consecutive points are neighbours on the grid
    (along Omega, and along A where a row turns).  Its own inverse."""
    width = len(grid.omegas)
    row, column = np.divmod(np.asarray(indices, dtype=np.int64), width)
    return row * width + np.where(row % 2 == 0, column, width - 1 - column)


def warm_block_count(grid, indices: Sequence[int]) -> int:
    """The number of tasks :func:`warm_tasks` makes of ``indices``."""
    return int(np.unique(_serpentine(grid, indices) // WARM_BLOCK).size)


def warm_tasks(grid, indices: Sequence[int]) -> Iterator[WarmTask]:
    """The tasks of the grid indices ``indices``, one per warm block holding any, made one
    at a time: the blocks are ``WARM_BLOCK`` consecutive positions of the serpentine order
    (:func:`_serpentine`), so each point of a block but the first has its grid neighbour
    before it.

    A row depends only on its block's points before it, never on the workers, the task
    order or which rows a resumed sweep already had: a resumed sweep's rows are byte for
    byte those of a clean one (the block's earlier points are solved again, not written).
    """
    positions = np.sort(_serpentine(grid, indices))
    blocks = positions // WARM_BLOCK
    starts = np.flatnonzero(np.diff(blocks, prepend=-1)) if positions.size else np.zeros(0, int)
    for k, start in enumerate(starts):
        stop = int(starts[k + 1]) if k + 1 < starts.size else positions.size
        wanted = positions[start:stop]
        first, last = int(blocks[start]) * WARM_BLOCK, int(wanted[-1])
        span = np.arange(first, last + 1)
        keep = np.isin(span, wanted)
        yield WarmTask(points=tuple(grid.point(int(i)) for i in _serpentine(grid, span)),
                       keep=tuple(bool(v) for v in keep))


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


# -- the local pool: workers that die with the sweep --------------------------------------------

_LEAVING = threading.Lock()


def _leave(status: int) -> None:
    """End a pool worker now, its unpacked FMUs removed (``os._exit``: no queue to join).

    One caller does it: the SIGTERM handler or the watchdog.  The lock is never waited
    for -- two SIGTERMs arrive together when the sweep's process group is signalled (the
    group's and the kernel's when the forkserver dies), and a handler that waited for a lock
    its own interrupted frame holds would deadlock; a second caller returns and lets the
    first finish.
    """
    if not _LEAVING.acquire(blocking=False):
        return
    remove_unpacked_fmus()
    os._exit(status)


def _watchdog(sweep_pid: int, parent_pid: int) -> None:
    while True:
        time.sleep(WATCHDOG_INTERVAL)
        if os.getppid() != parent_pid or not _pid_alive(sweep_pid):
            _leave(1)
            return  # another thread is leaving


def _worker_init(sweep_pid: int, forkserver_pid: int | None) -> None:
    """Pool worker set-up: ignore SIGINT (the sweep stops its workers), leave cleanly on
    SIGTERM, get SIGTERM when the forkserver dies (PR_SET_PDEATHSIG; a worker whose
    forkserver died before that is asked leaves at once) and, through a watchdog, leave
    when the sweep process or the forkserver is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda signum, frame: _leave(128 + signum))
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass
    parent = os.getppid() if forkserver_pid is None else forkserver_pid
    if os.getppid() != parent or not _pid_alive(sweep_pid):
        _leave(1)  # orphaned between the fork and the request above
    threading.Thread(target=_watchdog, args=(sweep_pid, parent), daemon=True,
                     name="sleigh-watchdog").start()


def _forkserver_pid() -> int | None:
    """The pid of this process's forkserver (started if need be), or None if unknown."""
    import multiprocessing.forkserver as forkserver

    try:
        forkserver.ensure_running()
        return forkserver._forkserver._forkserver_pid  # type: ignore[attr-defined]
    except (AttributeError, OSError):  # pragma: no cover - another multiprocessing
        return None


def _stop_forkserver() -> None:
    """Kill this process's forkserver (its workers get SIGTERM from the kernel and leave);
    the next pool starts a new one.  Used only when a pool is abandoned."""
    import multiprocessing.forkserver as forkserver

    server = getattr(forkserver, "_forkserver", None)
    pid = getattr(server, "_forkserver_pid", None)
    if pid is None:
        return
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    try:
        server._stop()  # closes its pipe and reaps it
    except (AttributeError, OSError, ChildProcessError):  # pragma: no cover
        pass


def _kill_pool(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Stop a pool now: SIGKILL its workers, then shut it down without joining the queue."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for stop in ("terminate", "kill"):  # SIGTERM: the worker removes its unpacked FMU
        for process in processes:
            try:
                getattr(process, stop)()
            except (OSError, ValueError, AttributeError):
                pass
        deadline = time.monotonic() + POOL_STOP_TIMEOUT
        for process in processes:
            try:
                process.join(timeout=max(0.0, deadline - time.monotonic()))
            except (OSError, ValueError, AssertionError):
                pass
        if not any(_is_alive(p) for p in processes):
            break
    _release_manager_thread(pool)
    pool.shutdown(wait=False, cancel_futures=True)
    _stop_forkserver()
    remove_stale_unpacked()  # the FMUs of workers that had no time to remove their own


def _release_manager_thread(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Let the pool's manager thread end once its workers are dead, and wait for it (bounded).

    The interpreter joins that thread at exit, without a timeout.  A worker killed while it
    wrote a result (a chunk's rows take more than one pipe write) would leave a partial
    message in the result pipe, and the manager would wait in ``recv`` for the rest: this
    process holds the pipe's writing end too, so no end of file would come.  With this
    process's copy of the writing end closed, such a read ends at end of file and the
    manager marks the pool broken and returns.  (A CI run once saw an interrupted sweep print
    "interrupted" and not end within 30 s under ASan; this is one cause that fits, not a
    reproduced one: see tests/test_interrupts.py, which now reports what was left.)
    """
    result_queue = getattr(pool, "_result_queue", None)
    writer = getattr(result_queue, "_writer", None)
    try:
        if writer is not None:
            writer.close()
    except OSError:  # pragma: no cover - already closed
        pass
    manager = getattr(pool, "_executor_manager_thread", None)
    if manager is not None and manager is not threading.current_thread():
        manager.join(timeout=POOL_STOP_TIMEOUT)


def _is_alive(process) -> bool:
    try:
        return process.is_alive()
    except (OSError, ValueError, AssertionError):
        return False


def _run_pool(tasks: Iterator[WarmTask], source: FmuSource,
              workers: int) -> Iterator[list[SweepRow]]:
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["harness.sweeps"])
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_worker_init,
        initargs=(os.getpid(), _forkserver_pid()))
    finished = False
    try:
        running: set[concurrent.futures.Future] = set()
        while True:
            # A bounded window of tasks: the points and rows in flight stay few.
            for task in itertools.islice(tasks, max(0, IN_FLIGHT_PER_WORKER * workers - len(running))):
                running.add(pool.submit(compute_chunk, source, task.points, task.keep))
            if not running:
                break
            done, running = concurrent.futures.wait(
                running, return_when=concurrent.futures.FIRST_COMPLETED)
            for future in done:
                try:
                    rows = future.result()
                except concurrent.futures.process.BrokenProcessPool:
                    raise SweepError("a worker process of the pool died (killed, or out of memory?)") from None
                yield rows
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:
            _kill_pool(pool)


def default_workers() -> int:
    """All cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
