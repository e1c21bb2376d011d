"""Issue 9, item 7 (and the Dask part of item 4): a real ``dask scheduler`` and ``dask
worker`` started as separate processes on 127.0.0.1, in another working directory, with
no path to the FMU; the FMU bytes travel with the tasks (checked by sha256).  A cluster
that loses every worker ends the sweep with one line and exit 2, the finished rows saved;
a worker that cannot open the FMU is named."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from harness.sweeps import SweepGrid, storage
from helpers.processes import (data_lines, environment, kill_session, sleigh, start,
                               wait_for_no_orphans, wait_until)

DASK = str(Path(sys.executable).with_name("dask"))


def _spawn(args: list[str], cwd: Path, env: dict, preexec_fn=None) -> subprocess.Popen:
    return subprocess.Popen([DASK, *args], cwd=cwd, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True,
                            preexec_fn=preexec_fn)


def _small_disk() -> None:
    """A worker whose files cannot exceed 16 kB (as on a full disk): writes fail with EFBIG."""
    import resource

    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (16384, 16384))


def _stop(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()
    kill_session(proc.pid)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """A dask scheduler process on 127.0.0.1 (its address)."""
    where = tmp_path_factory.mktemp("dask-scheduler")
    info = where / "scheduler.json"
    proc = _spawn(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                   "--scheduler-file", str(info)], where, environment(where))
    try:
        assert wait_until(lambda: info.exists() and info.stat().st_size > 0, 60)
        time.sleep(0.2)
        yield json.loads(info.read_text())["address"]
    finally:
        _stop(proc)


def _worker(scheduler: str, where: Path, name: str, preexec_fn=None, **env: str) -> subprocess.Popen:
    """A dask worker process (no nanny) in ``where``; the FMU is not on any path it knows."""
    where.mkdir(parents=True, exist_ok=True)
    environ = environment(where, SLEIGH_FMU=str(where / "no-such.fmu"), **env)
    return _spawn(["worker", scheduler, "--name", name, "--nthreads", "1", "--no-nanny",
                   "--host", "127.0.0.1", "--no-dashboard", "--local-directory", str(where)],
                  where, environ, preexec_fn)


def _wait_for_workers(scheduler: str, count: int) -> None:
    from distributed import Client

    with Client(scheduler, timeout=30, set_as_default=False) as client:
        client.wait_for_workers(count, timeout=60)


def test_fmu_bytes_are_shipped_and_rows_equal_a_local_run(tmp_path, scheduler):
    worker = _worker(scheduler, tmp_path / "elsewhere", "w-ship")
    try:
        _wait_for_workers(scheduler, 1)
        specs = ["--amplitude", "0:20:3", "--omega", "1,4.5"]
        dask = sleigh("sweep", *specs, "--out", "dask", "--scheduler", scheduler, "--json",
                      cwd=tmp_path)
        assert dask.returncode == 0, dask.stderr
        local = sleigh("sweep", *specs, "--out", "local", "--workers", "1", cwd=tmp_path)
        assert local.returncode == 0, local.stderr
    finally:
        _stop(worker)
    assert json.loads(dask.stdout)["converged"] == 6
    assert (tmp_path / "dask" / "sweep.csv").read_bytes() == (tmp_path / "local" / "sweep.csv").read_bytes()


def test_a_worker_that_cannot_open_the_fmu_is_named(tmp_path, scheduler):
    # Its disk is full: the shipped FMU (48 kB) cannot be written.
    worker = _worker(scheduler, tmp_path / "broken", "w-broken", preexec_fn=_small_disk)
    try:
        _wait_for_workers(scheduler, 1)
        proc = sleigh("sweep", "--amplitude", "1,2", "--omega", "1", "--out", "out",
                      "--scheduler", scheduler, cwd=tmp_path, timeout=60)
    finally:
        _stop(worker)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert lines[0].startswith("sleigh sweep: error: Dask worker w-broken (tcp://127.0.0.1:"), lines
    assert "cannot open the FMU" in lines[0] and "File too large" in lines[0], lines


def test_losing_every_worker_ends_the_sweep_with_its_rows_saved(tmp_path, scheduler):
    worker = _worker(scheduler, tmp_path / "doomed", "w-doomed")
    sweep = None
    try:
        _wait_for_workers(scheduler, 1)
        specs = ("0.5:40:400", "0.5:20:40")  # 16000 points: far more than finish here
        sweep = start("sweep", "--amplitude", specs[0], "--omega", specs[1], "--out", "out",
                      "--scheduler", scheduler, "--worker-timeout", "2", cwd=tmp_path)
        journal = tmp_path / "out" / "sweep.csv.partial"
        assert wait_until(lambda: data_lines(journal) >= 64, 60)
        _stop(worker)  # SIGKILL: the cluster has no worker left
        killed = time.monotonic()
        _, err = sweep.communicate(timeout=60)
        elapsed = time.monotonic() - killed
        orphans = wait_for_no_orphans(sweep.pid)
    finally:
        _stop(worker)
        if sweep is not None:
            kill_session(sweep.pid)
    lines = err.strip().splitlines()
    assert sweep.returncode == 2 and len(lines) == 1, err  # was: waits silently forever
    assert "no Dask worker at tcp://127.0.0.1:" in lines[0] and "for 2 s" in lines[0], lines
    assert elapsed < 15, elapsed
    assert orphans == []
    grid = SweepGrid.from_specs(*specs)
    rows = storage.read_csv_rows(tmp_path / "out" / "sweep.csv", set(grid.points))
    assert 64 <= len(rows) < grid.size and not journal.exists()


def test_a_worker_checks_the_fmu_sha256(fmu_path):
    from harness.errors import SweepError
    from harness.sweeps.backends import FmuSource, compute_chunk

    good = FmuSource.from_path(fmu_path, ship=True)
    assert len(compute_chunk(good, [(1.0, 1.0)])) == 1
    tampered = FmuSource(sha256=good.sha256, data=good.data[:-1] + bytes([good.data[-1] ^ 1]))
    with pytest.raises(SweepError, match=r"^worker process \d+: the FMU bytes received have sha256 "):
        compute_chunk(tampered, [(1.0, 1.0)])
    moved = FmuSource(sha256="0" * 64, path=str(fmu_path))
    with pytest.raises(SweepError, match=r"the FMU .* have sha256 .*, not the sweep's 000000000000"):
        compute_chunk(moved, [(1.0, 1.0)])
