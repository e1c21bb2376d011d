"""Local process pools whose workers die with the process that started them.

Used by the sweeps (:mod:`harness.sweeps.backends`, one task per warm block of the grid)
and by ``sleigh run`` over several scenario files (one task per scenario).

A worker ignores SIGINT (the parent stops its workers), leaves cleanly on SIGTERM (its
unpacked FMUs removed), asks the kernel for SIGTERM when its parent dies (the process it
was forked from on Linux, or the forkserver elsewhere), and a watchdog thread ends a worker
whose parent is gone.  An interrupted or failed pool is killed, never joined, so that
Ctrl-C or SIGTERM ends the command at once.
"""
from __future__ import annotations

import concurrent.futures
import ctypes
import itertools
import multiprocessing
import os
import signal
import sys
import threading
import time
from typing import Any, Callable, Iterable, Iterator, Sequence

from .errors import HarnessError
from .fileio import signals_held
from .interrupts import raise_pending
from .fmu.plant import _pid_alive, remove_stale_unpacked, remove_unpacked_fmus

__all__ = ["run_pool", "default_workers", "IN_FLIGHT_PER_WORKER", "WATCHDOG_INTERVAL"]

#: Tasks queued or running per worker at any time (the rest are submitted as tasks finish).
IN_FLIGHT_PER_WORKER = 4
#: Seconds between a pool worker's checks that its parent is alive.
WATCHDOG_INTERVAL = 0.5
#: Longest wait for a task with SIGINT/SIGTERM held (the delay before an interrupt acts).
SIGNAL_POLL = 0.05
#: Seconds an interrupted pool gives its workers to leave after SIGTERM, before SIGKILL.
POOL_STOP_TIMEOUT = 1.0

_LEAVING = threading.Lock()


def _leave(status: int) -> None:
    """End a pool worker now, its unpacked FMUs removed (``os._exit``: no queue to join).

    One caller does it: the SIGTERM handler or the watchdog.  The lock is never waited
    for -- two SIGTERMs arrive together when the command's process group is signalled (the
    group's and the kernel's when the forkserver dies), and a handler that waited for a lock
    its own interrupted frame holds would deadlock; a second caller returns and lets the
    first finish.
    """
    if not _LEAVING.acquire(blocking=False):
        return
    remove_unpacked_fmus()
    os._exit(status)


def _watchdog(owner_pid: int, parent_pid: int) -> None:
    while True:
        time.sleep(WATCHDOG_INTERVAL)
        if os.getppid() != parent_pid or not _pid_alive(owner_pid):
            _leave(1)
            return  # another thread is leaving


def _worker_init(owner_pid: int, forkserver_pid: int | None) -> None:
    """Pool worker set-up: ignore SIGINT (the owner stops its workers), leave cleanly on
    SIGTERM, get SIGTERM when its parent dies (the owner it was forked from, or the
    forkserver: ``forkserver_pid``; PR_SET_PDEATHSIG; a worker whose parent died before that
    is asked leaves at once) and, through a watchdog, leave when the owner or that parent is
    gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda signum, frame: _leave(128 + signum))
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass
    parent = os.getppid() if forkserver_pid is None else forkserver_pid
    if os.getppid() != parent or not _pid_alive(owner_pid):
        _leave(1)  # orphaned between the fork and the request above
    threading.Thread(target=_watchdog, args=(owner_pid, parent), daemon=True,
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
    wrote a result (a task's result takes more than one pipe write) would leave a partial
    message in the result pipe, and the manager would wait in ``recv`` for the rest: this
    process holds the pipe's writing end too, so no end of file would come.  With this
    process's copy of the writing end closed, such a read ends at end of file and the
    manager marks the pool broken and returns.  The join is bounded: a manager blocked for
    another reason (a future's lock held by an interrupted wait, which :func:`run_pool`
    prevents by holding the signals there) must not hang the interrupted command here too.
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


def _pool_context(preload: Sequence[str]) -> tuple[multiprocessing.context.BaseContext, int | None]:
    """The pool's start method and the workers' parent pid.

    Linux: ``fork`` from this process, which has imported the harness already and holds no
    FMU instance a worker would use -- a worker then starts in milliseconds instead of the
    ~0.55 s a fresh interpreter spends importing numpy, fmpy and the harness before the
    first fork (serial: it was most of a 2-worker sweep's start-up).  Elsewhere (macOS,
    where forking a process that loaded system frameworks is unsafe): the forkserver,
    preloaded with the modules ``preload``."""
    if sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork"), os.getpid()
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(preload))
    return context, _forkserver_pid()


def run_pool(function: Callable[..., Any], arguments: Iterable[tuple], workers: int, *,
             preload: Sequence[str] = ("harness",),
             broken: Callable[[], HarnessError]) -> Iterator[tuple[int, Any]]:
    """``(k, function(*arguments[k]))`` for every task, in the order they finish, from a pool
    of ``workers`` processes (at most :data:`IN_FLIGHT_PER_WORKER` tasks a worker submitted
    at a time: ``arguments`` is read lazily).

    A task's exception is raised here, and the pool is killed; so is it when the caller
    stops iterating (an interrupt, an error of its own).  A worker that died (killed, out of
    memory) raises ``broken()``.  ``function`` and the arguments must pickle (a module-level
    function); ``preload`` names the modules the forkserver imports where there is no fork.
    """
    context, parent = _pool_context(preload)
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_worker_init,
        initargs=(os.getpid(), parent))
    tasks = enumerate(arguments)
    finished = False
    try:
        running: dict[concurrent.futures.Future, int] = {}
        while True:
            # SIGINT and SIGTERM are held while concurrent.futures holds its locks, and raised
            # when the block ends (SIGNAL_POLL at most): raised inside wait()'s acquisition of
            # the futures' locks, an interrupt leaves some of them held by this thread for good,
            # and the pool's manager thread then blocks on one for ever (the interpreter joins it
            # at exit: a command that said "interrupted" and never ended).
            with signals_held():
                for k, args in itertools.islice(
                        tasks, max(0, IN_FLIGHT_PER_WORKER * workers - len(running))):
                    running[pool.submit(function, *args)] = k
                if not running:
                    break
                done, _ = concurrent.futures.wait(
                    running, timeout=SIGNAL_POLL, return_when=concurrent.futures.FIRST_COMPLETED)
            raise_pending()  # a Ctrl-C a finaliser swallowed: the pool is killed below
            for future in done:
                k = running.pop(future)
                try:
                    value = future.result()
                except concurrent.futures.process.BrokenProcessPool:
                    raise broken() from None
                yield k, value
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
