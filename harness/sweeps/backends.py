"""Execution back-ends of a sweep: in this process or a local process pool (a Dask cluster:
:mod:`harness.sweeps.cluster`).  Each yields lists of rows as they finish, with a bounded
window of tasks in flight (one task per warm block of the grid, :func:`~harness.sweeps.blocks.warm_tasks`); a
worker keeps one FMU instance per thread and resets it per point.

The FMU travels as an :class:`FmuSource`: its sha256 and either a path (the local pool:
the same machine) or its bytes (Dask: the workers need no shared path).  A worker checks
the sha256 before it opens the FMU, so every row of a sweep comes from the same FMU.

Local pool workers die with the sweep: they ignore SIGINT (the sweep stops them), ask the
kernel for SIGTERM when their parent (the sweep process, forked from on Linux, or the
forkserver) dies, and a watchdog thread ends a
worker whose sweep process is gone.  An interrupted or failed pool is killed, never
joined, so that Ctrl-C or SIGTERM ends the sweep at once.
"""
from __future__ import annotations

import atexit
import concurrent.futures
import ctypes
import functools
import itertools
import multiprocessing
import multiprocessing.util
import os
import signal
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence


from ..analysis.limit_cycle import find_limit_cycle
from ..errors import HarnessError, SweepError
from ..fileio import signals_held
from ..fmu.plant import (Plant, _pid_alive, open_plant, remove_stale_unpacked,
                         remove_unpacked_fmus)
from .blocks import Neighbours, WarmTask
from .rows import SweepRow
from .storage import fmu_sha256

__all__ = ["compute_point", "compute_chunk", "default_workers", "FmuSource", "WATCHDOG_INTERVAL"]

#: Tasks queued or running per worker at any time (the rest are made as tasks finish).
IN_FLIGHT_PER_WORKER = 4
#: Seconds between a pool worker's checks that its sweep process is alive.
WATCHDOG_INTERVAL = 0.5
#: Longest wait for a task with SIGINT/SIGTERM held (the delay before an interrupt acts).
SIGNAL_POLL = 0.05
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
    SIGTERM, get SIGTERM when its parent dies (the sweep process it was forked from, or the
    forkserver: ``forkserver_pid``; PR_SET_PDEATHSIG; a worker whose parent died before that
    is asked leaves at once) and, through a watchdog, leave when the sweep process or that
    parent is gone."""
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
    manager marks the pool broken and returns.  The join is bounded: a manager blocked for
    another reason (a future's lock held by an interrupted wait, which :func:`_run_pool`
    prevents by holding the signals there) must not hang the interrupted sweep here too.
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


def _pool_context() -> tuple[multiprocessing.context.BaseContext, int | None]:
    """The pool's start method and the workers' parent pid.

    Linux: ``fork`` from this process, which has imported the harness already and holds no
    FMU (it only hashes the file) -- a worker then starts in milliseconds instead of the
    ~0.55 s a fresh interpreter spends importing numpy, fmpy and the harness before the
    first fork (serial: it was most of a 2-worker sweep's start-up, issue 20).  Elsewhere
    (macOS, where forking a process that loaded system frameworks is unsafe): the
    forkserver, preloaded with the sweep modules."""
    if sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork"), os.getpid()
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["harness.sweeps"])
    return context, _forkserver_pid()


def _run_pool(tasks: Iterator[WarmTask], source: FmuSource,
              workers: int) -> Iterator[list[SweepRow]]:
    context, parent = _pool_context()
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_worker_init,
        initargs=(os.getpid(), parent))
    finished = False
    try:
        running: set[concurrent.futures.Future] = set()
        while True:
            # SIGINT and SIGTERM are held while concurrent.futures holds its locks, and raised
            # when the block ends (SIGNAL_POLL at most): raised inside wait()'s acquisition of
            # the futures' locks, an interrupt leaves some of them held by this thread for good,
            # and the pool's manager thread then blocks on one for ever (the interpreter joins it
            # at exit: a sweep that said "interrupted" and never ended).
            with signals_held():
                # A bounded window of tasks: the points and rows in flight stay few.
                for task in itertools.islice(tasks, max(0, IN_FLIGHT_PER_WORKER * workers - len(running))):
                    running.add(pool.submit(compute_chunk, source, task.points, task.keep))
                if not running:
                    break
                done, running = concurrent.futures.wait(
                    running, timeout=SIGNAL_POLL, return_when=concurrent.futures.FIRST_COMPLETED)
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
