"""Issue 9, item 5: SIGINT, SIGTERM and SIGKILL to a real ``sleigh sweep --workers 2``
(a process group of its own) end it within 5 s, with its finished rows saved and no
process of its session (forkserver, workers, resource tracker) left behind (``ps``)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from harness.sweeps import SweepGrid, storage
from helpers.paths import ROOT
from helpers.processes import (communicate_or_explain, data_lines, environment, kill_session, start,
                               wait_for_no_orphans, wait_until)

SPECS = ("0.5:40:400", "0.5:20:40")  # 16000 points: ~8 s on 2 workers, never finished here
LIMIT = 5.0


@pytest.mark.parametrize("signum, to_group, status", [
    (signal.SIGINT, True, 130), (signal.SIGINT, True, 130), (signal.SIGINT, True, 130),
    (signal.SIGINT, False, 130), (signal.SIGTERM, False, 143), (signal.SIGTERM, True, 143),
    (signal.SIGKILL, False, -9),
], ids=["int-group-1", "int-group-2", "int-group-3", "int-main", "term-main", "term-group",
        "kill-main"])
def test_signals_end_the_sweep_with_rows_saved_and_no_orphans(tmp_path, signum, to_group, status):
    out = tmp_path / "out"
    proc = start("sweep", "--amplitude", SPECS[0], "--omega", SPECS[1], "--out", "out",
                 "--workers", "2", cwd=tmp_path, env=environment(tmp_path, PYTHONFAULTHANDLER="1"))
    try:
        journal = out / "sweep.csv.partial"
        assert wait_until(lambda: data_lines(journal) >= 20, 60), proc.stderr
        sent = time.monotonic()
        if to_group:
            os.killpg(proc.pid, signum)  # what Ctrl-C in a terminal does
        else:
            proc.send_signal(signum)
        _, err = communicate_or_explain(proc, 30)
        elapsed = time.monotonic() - sent
        orphans = wait_for_no_orphans(proc.pid, timeout=LIMIT)
    finally:
        kill_session(proc.pid)
    assert proc.returncode == status, err
    assert elapsed < LIMIT, f"took {elapsed:.1f} s to end"
    assert orphans == [], orphans
    assert "Traceback" not in err, err
    grid = SweepGrid.from_specs(*SPECS)
    if signum == signal.SIGKILL:  # no chance to save: the journal keeps the rows
        _, rows = storage.read_journal(journal, set(grid.points))
        assert len(rows) >= 20
    else:
        assert err.strip().splitlines()[-1] == ("sleigh sweep: interrupted" if signum == signal.SIGINT
                                                else "sleigh sweep: terminated")
        assert not journal.exists()
        rows = storage.read_csv_rows(out / "sweep.csv", set(grid.points))
        assert 20 <= len(rows) < grid.size
    assert not (out / "sweep.csv.lock").exists() or signum == signal.SIGKILL
    # No unpacked FMU of a worker is left in TMPDIR (item 16), even after SIGKILL of the
    # sweep: its workers get SIGTERM from the kernel when the forkserver goes.
    left = lambda: list((tmp_path / "scratch").glob("sleigh-fmu-*"))  # noqa: E731
    assert wait_until(lambda: not left(), LIMIT), left()


def test_a_ctrl_c_swallowed_by_a_finaliser_stops_the_sweep_within_a_batch(tmp_path):
    """SIGINT sent from inside a ``__del__`` the cycle collector runs (Python drops the
    KeyboardInterrupt there) once the journal holds some rows: the sweep stops as for a Ctrl-C, its
    finished rows saved, instead of running the grid to its end and only then exiting 130.
    One worker: the sweep's own process then computes, so its collector runs all along (a
    pool's parent mostly waits, and collects only at the start and the end)."""
    helper = ROOT / "tests" / "helpers" / "swallowed_interrupt.py"
    started = time.monotonic()
    proc = subprocess.run([sys.executable, str(helper), "out/sweep.csv.partial@40", "sweep",
                           "--amplitude", SPECS[0], "--omega", SPECS[1], "--out", "out",
                           "--workers", "1"], cwd=tmp_path, env=environment(tmp_path),
                          capture_output=True, text=True, timeout=120)
    took = time.monotonic() - started
    assert "Exception ignored in" in proc.stderr
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.endswith("sleigh sweep: interrupted\n")
    grid = SweepGrid.from_specs(*SPECS)
    rows = storage.read_csv_rows(tmp_path / "out" / "sweep.csv", set(grid.points))
    assert 1 <= len(rows) < grid.size // 4, len(rows)  # was: every row, the grid run to its end
    assert not (tmp_path / "out" / "sweep.csv.partial").exists()
    assert took < 60, took
