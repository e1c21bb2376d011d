"""The local pools of :mod:`harness.workers`: a pool whose arguments are not all known at the
start (PENDING), and the serial worker a run starts beside its pool."""
from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from harness.errors import HarnessError
from harness.workers import PENDING, SerialWorker, fork_pools, run_pool

pytestmark = pytest.mark.skipif(not fork_pools(), reason="the serial worker forks (Linux)")


class Died(HarnessError):
    pass


def _square(x: int) -> int:
    return x * x


def _fails_on(x: int, bad: int) -> int:
    if x == bad:
        raise ValueError(f"bad value {x}")
    return x


def _dies_on(x: int, bad: int) -> int:
    if x == bad:
        os._exit(3)
    return x


def _sleeps(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def test_a_pool_reads_its_arguments_again_after_pending():
    # The tasks become known one at a time, later than the pool asks: PENDING in between.
    released = time.monotonic() + 0.3
    asked = []

    def arguments():
        for x in range(5):
            while time.monotonic() < released + 0.05 * x:
                asked.append(x)
                yield PENDING
            yield (x,)

    found = dict(run_pool(_square, arguments(), 2, broken=Died))
    assert found == {k: k * k for k in range(5)}   # k counts the tasks, not the PENDINGs
    assert len(asked) >= 2


def test_the_serial_worker_sends_each_result_in_order():
    before = set(threading.enumerate())
    with SerialWorker(_square, [(x,) for x in range(6)], broken=Died) as worker:
        assert set(threading.enumerate()) - before == set()   # none here: a later fork is safe
        found = []
        deadline = time.monotonic() + 30
        while not worker.finished and time.monotonic() < deadline:
            found += worker.results(0.05)
    assert found == [(k, k * k) for k in range(6)]
    assert worker.results() == []


def test_a_task_error_of_the_serial_worker_is_raised_here():
    with SerialWorker(_fails_on, [(0, 1), (1, 1), (2, 1)], broken=Died) as worker:
        with pytest.raises(ValueError, match="bad value 1"):
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                worker.results(0.05)
        pid = worker._process.pid
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)   # it stopped at the failed task, and was reaped


def test_a_dead_serial_worker_is_reported_by_broken():
    with SerialWorker(_dies_on, [(0, 1), (1, 1), (2, 1)], broken=Died) as worker:
        with pytest.raises(Died):
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                worker.results(0.05)


def test_leaving_stops_a_serial_worker_at_once():
    began = time.monotonic()
    with SerialWorker(_sleeps, [(60.0,)], broken=Died) as worker:
        assert worker.results(0.2) == []
        pid = worker._process.pid
    assert time.monotonic() - began < 10.0
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)   # reaped


def test_the_serial_worker_ignores_sigint_like_a_pool_worker():
    # Ctrl-C reaches the whole process group: the owner, not the worker, decides.
    with SerialWorker(_sleeps, [(0.5,)], broken=Died) as worker:
        time.sleep(0.2)
        os.kill(worker._process.pid, signal.SIGINT)
        found = []
        deadline = time.monotonic() + 30
        while not worker.finished and time.monotonic() < deadline:
            found += worker.results(0.05)
    assert found == [(0, 0.5)]
