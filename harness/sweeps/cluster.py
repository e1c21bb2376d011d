"""The Dask back-end of a sweep: chunks of points sent to a cluster's workers (the FMU's
bytes travel with each task, checked there by sha256), a bounded window of tasks in
flight, and a clear error once the cluster has had no worker for a while."""
from __future__ import annotations

import itertools
import time
from typing import Iterator, Sequence

from .. import defaults
from ..errors import HarnessError, SweepError
from .backends import IN_FLIGHT_PER_WORKER, FmuSource, _chunks, compute_chunk
from .rows import SweepRow

__all__ = ["DASK_MAX_CHUNK", "DASK_TASKS_PER_WORKER", "DASK_POLL_INTERVAL", "DASK_WAIT_STEP"]

#: Chunks on a Dask cluster: larger (each task costs the scheduler, the client and the
#: worker a few messages) and about DASK_TASKS_PER_WORKER per worker.
DASK_MAX_CHUNK = 256
DASK_TASKS_PER_WORKER = 8
#: Seconds between checks of a Dask cluster's workers while waiting for rows.
DASK_POLL_INTERVAL = 0.5
#: Seconds between looks for finished Dask tasks.
DASK_WAIT_STEP = 0.02


def _connect(scheduler: str, timeout: float):
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a dependency of the project
        raise SweepError("--scheduler needs the 'distributed' package (pip install distributed)") from None
    _check_address(scheduler)
    try:
        return Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SweepError(f"cannot reach the scheduler {scheduler!r}: {message}") from None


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


def _run_dask(points: Sequence[tuple[float, float]], source: FmuSource, client,
              worker_timeout: float = defaults.WORKER_TIMEOUT) -> Iterator[list[SweepRow]]:
    """Rows from the Dask cluster of ``client``; SweepError once the cluster has had no
    worker for ``worker_timeout`` seconds (the rows finished so far are kept)."""
    from distributed import as_completed

    running: set = set()
    try:
        threads = max(1, sum(client.nthreads().values()))
        chunks = _chunks(points, threads, max_chunk=DASK_MAX_CHUNK,
                         tasks_per_worker=DASK_TASKS_PER_WORKER)
        finished = as_completed(loop=client.loop)

        def submit() -> None:
            """Keep IN_FLIGHT_PER_WORKER tasks per worker thread on the cluster."""
            for chunk in itertools.islice(chunks, max(0, IN_FLIGHT_PER_WORKER * threads - len(running))):
                future = client.submit(compute_chunk, source, chunk, pure=False)
                running.add(future)
                finished.add(future)

        submit()
        unfinished = len(points)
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
