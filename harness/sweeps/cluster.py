"""The Dask back-end of a sweep: the warm blocks of points (one task each, as in the local
pool: :func:`harness.sweeps.blocks.warm_tasks`) sent to a cluster's workers (the FMU's
bytes travel with each task, checked there by sha256), a bounded window of tasks in
flight, and a clear error once the cluster has had no worker for a while."""
from __future__ import annotations

import itertools
import threading
import time
from typing import Iterator

from .. import defaults
from ..errors import HarnessError, SweepError
from .backends import IN_FLIGHT_PER_WORKER, FmuSource, compute_chunk
from .blocks import WarmTask
from .rows import SweepRow

__all__ = ["DASK_POLL_INTERVAL", "DASK_WAIT_STEP"]

#: Seconds between checks of a Dask cluster's workers while waiting for rows.
DASK_POLL_INTERVAL = 0.5
#: Seconds between looks for finished Dask tasks.
DASK_WAIT_STEP = 0.02
#: Seconds the scheduler's probe and Client are given beyond the scheduler timeout.
CONNECT_GRACE = 1.0


def _connect(scheduler: str, timeout: float):
    """A Client of the scheduler at ``scheduler``, within ``timeout`` seconds or SweepError.

    ``Client(timeout=...)`` is no deadline: against a peer that accepts the connection and
    never answers it waits for ever (and a Client that failed prints a traceback when it is
    collected).  So the scheduler is first asked for its identity on a connection of our
    own, under ``asyncio.wait_for``; only a peer that answers gets a Client, which is made
    in a thread given the same deadline."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a dependency of the project
        raise SweepError("--scheduler needs the 'distributed' package (pip install distributed)") from None
    _check_address(scheduler)
    start = time.monotonic()
    _probe(scheduler, timeout)
    made: dict = {}

    def make() -> None:
        try:
            made["client"] = Client(scheduler, timeout=timeout, set_as_default=False)
        except BaseException as exc:  # handed to the sweep's thread
            made["error"] = exc

    thread = threading.Thread(target=make, name="sleigh-dask-connect", daemon=True)
    thread.start()
    thread.join(max(0.0, timeout - (time.monotonic() - start)) + CONNECT_GRACE)
    if thread.is_alive():
        raise SweepError(f"cannot reach the scheduler {scheduler!r}: no answer within "
                         f"{timeout:g} s (--scheduler-timeout)")
    exc = made.get("error")
    if exc is None:
        return made["client"]
    if isinstance(exc, (OSError, TimeoutError, ValueError, TypeError)):
        raise SweepError(f"cannot reach the scheduler {scheduler!r}: {_first_line(exc)}") from None
    raise exc


def _first_line(exc: BaseException) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def _probe(scheduler: str, timeout: float) -> None:
    """SweepError unless the scheduler answers an ``identity`` request within ``timeout`` s
    (connection, handshake and reply), on a connection closed before this returns."""
    import asyncio

    from distributed.comm import connect

    async def identity() -> None:
        comm = await connect(scheduler, timeout=timeout)
        try:
            await comm.write({"op": "identity", "n_workers": 0, "reply": True})
            reply = await comm.read()
        finally:
            comm.abort()
        if not isinstance(reply, dict) or "type" not in reply:
            raise ValueError(f"the peer is not a Dask scheduler (answered {str(reply)[:60]!r})")

    try:
        # The grace lets a connection refused until the timeout say so itself.
        asyncio.run(asyncio.wait_for(identity(), timeout + CONNECT_GRACE))
    except asyncio.TimeoutError:
        raise SweepError(f"cannot reach the scheduler {scheduler!r}: no answer within "
                         f"{timeout:g} s (--scheduler-timeout)") from None
    except (OSError, ValueError, TypeError) as exc:
        raise SweepError(f"cannot reach the scheduler {scheduler!r}: {_first_line(exc)}") from None


def _check_address(scheduler: str) -> None:
    """SweepError for an address a Client could not even parse (checked before a Client
    exists: a Client that fails to parse it leaves a 4 s, 9-line ``__del__`` traceback)."""
    from distributed.comm.addressing import parse_address, parse_host_port

    text = str(scheduler).strip()
    try:
        if not text:
            raise ValueError("empty address")
        scheme, location = parse_address(text)
        if scheme in ("tcp", "tls", "ws", "wss"):
            host, port = parse_host_port(location)
            if not host:
                raise ValueError(f"no host in {text!r}")
    except (ValueError, TypeError) as exc:
        raise SweepError(f"bad scheduler address {scheduler!r} ({exc}); expected tcp://HOST:PORT") from None


def _worker_count(client) -> int:
    try:
        return len(client.scheduler_info(n_workers=-1).get("workers", {}))
    except Exception:  # the scheduler itself gone: no workers either
        return 0


def _run_dask(tasks: Iterator[WarmTask], source: FmuSource, client,
              worker_timeout: float = defaults.WORKER_TIMEOUT,
              points: int = 0) -> Iterator[list[SweepRow]]:
    """Rows of ``tasks`` (``points`` rows in all) from the Dask cluster of ``client``; SweepError once the cluster has had no
    worker for ``worker_timeout`` seconds (the rows finished so far are kept)."""
    from distributed import as_completed

    running: set = set()
    try:
        threads = max(1, sum(client.nthreads().values()))
        chunks = iter(tasks)
        finished = as_completed(loop=client.loop)

        def submit() -> None:
            """Keep IN_FLIGHT_PER_WORKER tasks per worker thread on the cluster."""
            for chunk in itertools.islice(chunks, max(0, IN_FLIGHT_PER_WORKER * threads - len(running))):
                future = client.submit(compute_chunk, source, chunk.points, chunk.keep, pure=False)
                running.add(future)
                finished.add(future)

        submit()
        unfinished = points
        alone_since: float | None = None
        last_check = time.monotonic()
        while running:
            batch = finished.next_batch(block=False)
            for future in batch:
                running.discard(future)
                try:
                    rows = future.result()
                except HarnessError:
                    raise
                except Exception as exc:
                    message = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
                    raise SweepError(f"Dask task failed on {client.scheduler.address}: "
                                     f"{type(exc).__name__}: {message}") from None
                unfinished -= len(rows)
                yield rows
            if batch:
                submit()
                alone_since = None
                continue
            time.sleep(DASK_WAIT_STEP)
            now = time.monotonic()
            if now - last_check < DASK_POLL_INTERVAL:
                continue
            last_check = now
            count = _worker_count(client)
            if count > 0:
                alone_since = None
                threads = max(1, _thread_count(client, threads))
                submit()  # workers that joined get tasks too
            elif alone_since is None:
                alone_since = now
            elif now - alone_since >= worker_timeout:
                raise SweepError(f"no Dask worker at {client.scheduler.address} for "
                                 f"{worker_timeout:g} s; {unfinished} points unfinished "
                                 "(finished rows are saved; --resume continues)")
    finally:
        try:
            if running:
                client.cancel(list(running))
        finally:
            client.close()


def _thread_count(client, default: int) -> int:
    try:
        return sum(client.nthreads().values())
    except Exception:  # the scheduler gone: the next check says so
        return default
