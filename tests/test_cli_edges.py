"""Issue 9, items 11-18, against real ``sleigh`` processes: a bad scheduler address, the
reproduce output folder, negative SPECs, --help, unpacked FMUs left behind, progress bars
in logs, and the regression report."""
from __future__ import annotations

import fcntl
import json
import re
import os
import pty
import shutil
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest

from harness.fmu.plant import UNPACK_PREFIX
from helpers.paths import FMU_PATH, ROOT
from helpers.processes import (SLEIGH, environment, kill_session, rewrite_fmu, sleigh, start,
                               wait_until)


def _unpacked(tmp: Path) -> list[Path]:
    return sorted((tmp / "scratch").glob(UNPACK_PREFIX + "*"))


# -- 11: a bad --scheduler ---------------------------------------------------------------------

@pytest.mark.parametrize("address", ["nonsense", "", "tcp://:8786"])
def test_bad_scheduler_is_one_line_at_once(tmp_path, address):
    """One line, and no wait after it: the process ends within 2 s of printing its
    error (before the fix Client.__del__ added about 4 s and a 9-line traceback at exit).
    Timed from the line, not from the start, so the import of distributed, 1.5-3 s on a
    loaded machine, does not count."""
    proc = subprocess.Popen([*SLEIGH, "sweep", "--amplitude", "1", "--omega", "1", "--out", "out",
                             "--scheduler", address], cwd=tmp_path, env=environment(tmp_path),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        first = proc.stderr.readline()
        printed = time.monotonic()
        rest = proc.stderr.read()
        proc.wait(timeout=60)
        after = time.monotonic() - printed
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 2 and rest == "", first + rest
    assert first.startswith(f"sleigh sweep: error: bad scheduler address {address!r}"), first
    assert after < 2.0, after  # was: a further 4 s in Client.__del__ (the margin as before)
    assert not (tmp_path / "out").exists()


# -- 12, 13: the reproduce folder ------------------------------------------------------------------

def test_reproduce_refuses_an_empty_out_and_a_foreign_folder(tmp_path):
    proc = sleigh("reproduce", "--out", "", "--no-sweeps", "--quiet", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr == "sleigh reproduce: error: out must name a folder, got ''\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scratch"]  # was: 25 files here
    (tmp_path / "notes.txt").write_text("mine")
    proc = sleigh("reproduce", "--out", ".", "--no-sweeps", "--quiet", cwd=tmp_path)
    assert proc.returncode == 2 and "holds other files" in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "scratch"]


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_an_interrupted_reproduce_leaves_the_previous_output_whole(tmp_path):
    first = sleigh("reproduce", "--out", "results", "--no-sweeps", "--quiet", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = _snapshot(tmp_path / "results")
    assert "summary.json" in before and "figure_2.png" in before
    proc = start("reproduce", "--out", "results", "--no-sweeps", "--quiet", cwd=tmp_path)
    try:
        staged = lambda: [p for p in tmp_path.glob(".results.new-*/figure_3.png")]  # noqa: E731
        assert wait_until(lambda: bool(staged()), 60), "no new figure was written"
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        kill_session(proc.pid)
    assert proc.returncode == 130, err
    assert _snapshot(tmp_path / "results") == before  # was: new figures 2-3 beside old 4-8
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results", "scratch"]
    again = sleigh("reproduce", "--out", "results", "--no-sweeps", "--quiet", "--json", cwd=tmp_path)
    assert again.returncode == 0 and json.loads(again.stdout)["out"] == "results"
    assert sorted(_snapshot(tmp_path / "results")) == sorted(before)


SWALLOWED = [sys.executable, str(ROOT / "tests" / "helpers" / "swallowed_interrupt.py")]


def test_a_ctrl_c_swallowed_by_a_finaliser_still_stops_reproduce(tmp_path):
    """The CI failure of stop 28: Ctrl-C came while the collector ran a weakref callback,
    Python dropped the KeyboardInterrupt there ("Exception ignored in ..."), and reproduce
    swapped its new folder in and exited 0."""
    first = sleigh("reproduce", "--out", "results", "--no-sweeps", "--quiet", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = _snapshot(tmp_path / "results")
    proc = subprocess.run([*SWALLOWED, ".results.new-*/figure_3.png", "reproduce", "--out",
                           "results", "--no-sweeps", "--quiet", "--json"], cwd=tmp_path,
                          env=environment(tmp_path), capture_output=True, text=True, timeout=120)
    assert "Exception ignored in" in proc.stderr and "KeyboardInterrupt" in proc.stderr
    assert proc.returncode == 130, proc.stderr  # was: 0
    assert proc.stderr.endswith("sleigh reproduce: interrupted\n") and proc.stdout == ""
    assert _snapshot(tmp_path / "results") == before  # was: the new folder swapped in
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results", "scratch"]


def test_a_ctrl_c_swallowed_while_run_writes_is_no_success(tmp_path):
    """Swallowed while the outputs were being written: they are committed whole (the
    interrupt was not raised there) and the scenario's line is printed, as for each scenario
    that ends, but the command does not end as a success: exit 130."""
    scenario = ROOT / "scenarios" / "paper-turn.toml"
    proc = subprocess.run([*SWALLOWED, "out/.paper-turn.csv.*.tmp", "run", str(scenario),
                           "--out", "out", "--json"], cwd=tmp_path, env=environment(tmp_path),
                          capture_output=True, text=True, timeout=120)
    assert "Exception ignored in" in proc.stderr
    assert proc.returncode == 130, proc.stderr  # was: 0
    assert proc.stderr.endswith("sleigh run: interrupted\n")
    assert [json.loads(line)["name"] for line in proc.stdout.splitlines()] == ["paper-turn"]
    written = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert written == ["index.html", "paper-turn.csv", "paper-turn.json", "paper-turn.png"], written
    assert json.loads((tmp_path / "out" / "paper-turn.json").read_text())["name"] == "paper-turn"


# -- 14: negative SPECs ----------------------------------------------------------------------------

def test_a_spec_may_start_with_a_minus_sign(tmp_path):
    for option in (["--amplitude", "-2:2:3"], ["--amplitude=-2:2:3"]):
        out = f"out{len(option)}"
        proc = sleigh("sweep", *option, "--omega", "1", "--out", out, "--workers", "1", "--json",
                      cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr  # was: "expected one argument"
        assert json.loads(proc.stdout)["converged"] == 3
    a = (tmp_path / "out2" / "sweep.csv").read_text()
    assert a == (tmp_path / "out1" / "sweep.csv").read_text() and "\n-2.0,1.0," in a
    proc = sleigh("sweep", "--amplitude", "-x", "--omega", "1", "--out", "o", cwd=tmp_path)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1


# -- 15: --help ------------------------------------------------------------------------------------

def test_help_shows_defaults_and_caps(tmp_path):
    helps = {cmd: sleigh(cmd, "--help", cwd=tmp_path).stdout
             for cmd in ("sweep", "limit-cycle", "closed-paths", "paths", "turn", "hb", "bench")}
    flat = {cmd: " ".join(text.split()) for cmd, text in helps.items()}
    assert "--scheduler-timeout SCHEDULER_TIMEOUT seconds to wait for the scheduler (default: 10.0) (at most 86400)" in flat["sweep"]
    assert "(at most 256)" in flat["sweep"] and "(default: None)" not in flat["sweep"]
    assert "samples of the measured period (default: 256) (at most 100000)" in flat["limit-cycle"]
    assert "(default: 4) (at most 100000)" in flat["limit-cycle"]
    assert "(default: 200.0)" in flat["closed-paths"] and "(at most 100000)" in flat["closed-paths"]
    assert "(default: 10) (at most 10000)" in flat["paths"]
    assert "(default: 300.0)" in flat["turn"] and "at most 2000000 steps" in flat["turn"]
    assert "K harmonic pairs (default: 1) (at most 200)" in flat["hb"]
    assert "(default: 5) (at most 1000)" in flat["bench"]


# -- 16: unpacked FMUs -----------------------------------------------------------------------------

def test_no_unpacked_fmu_is_left_behind(tmp_path):
    env = environment(tmp_path)
    # A CLI run stopped by SIGTERM with its plant open.
    proc = start("turn", "--duration", "3000", cwd=tmp_path, env=env)
    try:
        assert wait_until(lambda: bool(_unpacked(tmp_path)), 60)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        kill_session(proc.pid)
    assert proc.returncode == 143 and err.strip() == "sleigh turn: terminated", err
    assert _unpacked(tmp_path) == []  # was: left in TMPDIR
    # A library user's process killed with SIGKILL: the next process removes its folder.
    script = "from harness.fmu import open_plant; p = open_plant(); print('open', flush=True); input()"
    victim = subprocess.Popen([sys.executable, "-c", script], env=env, cwd=tmp_path, text=True,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    assert victim.stdout.readline() == "open\n"
    assert len(_unpacked(tmp_path)) == 1
    victim.kill()
    victim.wait()
    assert len(_unpacked(tmp_path)) == 1  # nothing survives SIGKILL...
    ok = sleigh("limit-cycle", "--amplitude", "2", "--omega", "1", cwd=tmp_path, env=env)
    assert ok.returncode == 0, ok.stderr
    assert _unpacked(tmp_path) == []  # ...but the next plant removes a dead process's folder
    # A plant never closed, and an FMU that fails to instantiate: nothing left at exit.
    bad = rewrite_fmu(FMU_PATH, tmp_path / "bad.fmu", guid="{00000000-0000-0000-0000-000000000000}")
    script = ("from harness.fmu import open_plant; p = open_plant(); p.loop = p\n"
              f"try:\n    open_plant({str(bad)!r})\nexcept Exception as e:\n    print(type(e).__name__)")
    run = subprocess.run([sys.executable, "-c", script], env=env, cwd=tmp_path, text=True,
                         capture_output=True, timeout=60)
    assert run.stdout == "PlantError\n", run.stderr
    assert _unpacked(tmp_path) == []


# -- 17: progress bars -----------------------------------------------------------------------------

LONG = ["--amplitude", "0.5:40:60", "--omega", "0.5:20:20", "--workers", "1"]  # 1200 pt, ~3 s


def test_no_progress_bar_in_a_log(tmp_path):
    proc = sleigh("sweep", *LONG, "--out", "log", cwd=tmp_path)
    assert proc.returncode == 0 and proc.stderr == "", repr(proc.stderr[:200])  # was: \r updates


def test_the_progress_bar_is_shown_on_a_terminal(tmp_path):
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))  # a real width
    try:
        proc = subprocess.Popen([*SLEIGH, "sweep", *LONG, "--out", "tty"], cwd=tmp_path,
                                env=environment(tmp_path), stdout=subprocess.DEVNULL, stderr=slave)
        os.close(slave)
        seen = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
        proc.wait(timeout=60)
    finally:
        os.close(master)
    assert proc.returncode == 0
    assert b"sweep:" in seen and b"\r" in seen


# -- 18: regression --------------------------------------------------------------------------------

def test_regression_report_and_band_cap(tmp_path):
    proc = sleigh("regression", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "0x its band" not in proc.stdout  # was: "worst signal u at 0x its band"
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 3, proc.stdout
    for line in lines:  # exact, or a positive multiple of the band (never "0x")
        match = re.search(r"worst signal \S+ at ([0-9.e+-]+)x its band", line)
        assert ("every signal equals its reference exactly" in line
                or (match is not None and float(match.group(1)) > 0.0)), line
    refs = tmp_path / "refs"
    shutil.copytree(ROOT / "harness" / "data" / "regression", refs)
    tolerances = json.loads((refs / "tolerances.json").read_text())
    tolerances["default"] = {"abs": 1e300, "rel": 1e-8}
    (refs / "tolerances.json").write_text(json.dumps(tolerances))
    proc = sleigh("regression", "--dir", str(refs), cwd=tmp_path)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr  # was: accepted
    assert "abs = 1e+300, above the cap 0.001" in lines[0], lines
