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
import multiprocessing
import os
import signal
import sys
import threading
import time
from typing import Any, Callable, Iterable, Iterator, Sequence

from .errors import HarnessError
from .fileio import signals_held
from .fmu.plant import _pid_alive, remove_stale_unpacked, remove_unpacked_fmus

__all__ = ["run_pool", "SerialWorker", "PENDING", "default_workers", "fork_pools",
           "IN_FLIGHT_PER_WORKER", "WATCHDOG_INTERVAL"]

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


def fork_pools() -> bool:
    """Whether pools fork from this process (Linux): their workers then start with what
    this process has loaded and made (see :func:`_pool_context`)."""
    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def _pool_context(preload: Sequence[str]) -> tuple[multiprocessing.context.BaseContext, int | None]:
    """The pool's start method and the workers' parent pid.

    Linux: ``fork`` from this process, which has imported the harness already and holds no
    FMU instance a worker would use -- a worker then starts in milliseconds instead of the
    ~0.55 s a fresh interpreter spends importing numpy, fmpy and the harness before the
    first fork (serial: it was most of a 2-worker sweep's start-up).  Elsewhere (macOS,
    where forking a process that loaded system frameworks is unsafe): the forkserver,
    preloaded with the modules ``preload``."""
    if fork_pools():
        return multiprocessing.get_context("fork"), os.getpid()
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(preload))
    return context, _forkserver_pid()


#: An item of :func:`run_pool`'s arguments: nothing to submit yet (the next task depends on
#: work elsewhere); the arguments are read again after the next task ends or SIGNAL_POLL.
PENDING = object()


def run_pool(function: Callable[..., Any], arguments: Iterable[Any], workers: int, *,
             preload: Sequence[str] = ("harness",),
             broken: Callable[[], HarnessError]) -> Iterator[tuple[int, Any]]:
    """``(k, function(*arguments[k]))`` for every task, in the order they finish, from a pool
    of ``workers`` processes (at most :data:`IN_FLIGHT_PER_WORKER` tasks a worker submitted
    at a time: ``arguments`` is read lazily).  An item :data:`PENDING` of ``arguments`` is
    no task (``k`` counts tasks only): reading stops there until a task ends or
    :data:`SIGNAL_POLL` passes, and the iterator must not wait for its next task itself.

    A task's exception is raised here, and the pool is killed; so is it when the caller
    stops iterating (an interrupt, an error of its own).  A worker that died (killed, out of
    memory) raises ``broken()``.  ``function`` and the arguments must pickle (a module-level
    function); ``preload`` names the modules the forkserver imports where there is no fork.
    """
    context, parent = _pool_context(preload)
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_worker_init,
        initargs=(os.getpid(), parent))
    tasks = iter(arguments)
    submitted, exhausted = 0, False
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
                while not exhausted and len(running) < IN_FLIGHT_PER_WORKER * workers:
                    args = next(tasks, _NO_MORE)
                    if args is _NO_MORE:
                        exhausted = True
                    elif args is PENDING:
                        break
                    else:
                        running[pool.submit(function, *args)] = submitted
                        submitted += 1
                if not running:
                    if exhausted:
                        break
                    time.sleep(SIGNAL_POLL)  # every task submitted has ended: PENDING
                    continue
                done, _ = concurrent.futures.wait(
                    running, timeout=SIGNAL_POLL, return_when=concurrent.futures.FIRST_COMPLETED)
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


_NO_MORE = object()


class SerialWorker:
    """One worker process, forked from this one (Linux), that runs ``function(*args)`` for
    each of ``arguments`` in order and sends each result back as it ends; :meth:`results`
    takes those arrived.  Its signals and its end with this process are a pool worker's
    (:func:`_worker_init`).  It runs beside a pool forked later, from this process as it is
    then (see :func:`harness.scenarios.batch.run_scenarios`); unlike a pool it leaves no
    thread in this process, so that later fork is safe.

    A task's exception is raised by :meth:`results` (the worker stops there; results taken
    in the same call are dropped with it: the caller abandons the run), and the process
    dead before its last result raises ``broken()``.  Use it as a context manager: leaving
    stops the process if it still runs."""

    def __init__(self, function: Callable[..., Any], arguments: Sequence[tuple], *,
                 broken: Callable[[], HarnessError]) -> None:
        context = multiprocessing.get_context("fork")
        self._reader, writer = context.Pipe(duplex=False)
        self._broken = broken
        self._left = len(arguments)
        self._process = context.Process(
            target=_serial_worker, args=(function, list(arguments), writer, os.getpid()),
            name="sleigh-serial-worker", daemon=True)
        self._process.start()
        writer.close()   # only the worker writes: its death is then the pipe's end of file

    @property
    def finished(self) -> bool:
        """Whether every result has been taken."""
        return self._left == 0

    def results(self, timeout: float = 0.0) -> list[tuple[int, Any]]:
        """``(k, function(*arguments[k]))`` of the tasks that ended since the last call,
        waiting up to ``timeout`` seconds for the first (none: never waits)."""
        found: list[tuple[int, Any]] = []
        while self._left and self._reader.poll(0.0 if found else timeout):
            try:
                k, ok, value = self._reader.recv()
            except (EOFError, OSError):
                raise self._broken() from None
            if not ok:
                raise value
            found.append((k, value))
            self._left -= 1
        return found

    def close(self) -> None:
        """Stop the process now if it still runs (SIGTERM, then SIGKILL), and reap it."""
        process = self._process
        for stop in ("terminate", "kill"):
            if not _is_alive(process):
                break
            getattr(process, stop)()
            process.join(timeout=POOL_STOP_TIMEOUT)
        process.join(timeout=POOL_STOP_TIMEOUT)
        self._reader.close()
        remove_stale_unpacked()

    def __enter__(self) -> "SerialWorker":
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()


def _serial_worker(function: Callable[..., Any], arguments: list[tuple], writer,
                   owner_pid: int) -> None:
    _worker_init(owner_pid, None)
    for k, args in enumerate(arguments):
        try:
            message = (k, True, function(*args))
        except BaseException as exc:  # sent back and raised there, as a pool's would be
            message = (k, False, exc)
        try:
            writer.send(message)
        except Exception as exc:  # noqa: BLE001 - any pickling failure
            writer.send((k, False, HarnessError(f"internal: a task's result does not pickle: "
                                                f"{exc}")))
        if not message[1]:
            break
    writer.close()


def default_workers() -> int:
    """All cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
