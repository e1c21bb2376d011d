"""Real ``sleigh`` processes for the reliability tests (issue 9): run one, start one in its
own session (so that a signal reaches its whole process group and orphans can be found
with ``ps``), and FMU copies that differ from the real one."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

from helpers.paths import ROOT

SLEIGH = [sys.executable, "-m", "harness"]


def environment(tmp: Path, **extra: str) -> dict[str, str]:
    """The environment of a test process: its temporary files inside ``tmp``."""
    scratch = tmp / "scratch"
    scratch.mkdir(exist_ok=True)
    return {**os.environ, "TMPDIR": str(scratch), "PYTHONPATH": str(ROOT), **extra}


def sleigh(*args: str, cwd: Path, env: dict[str, str] | None = None,
           timeout: float = 120) -> subprocess.CompletedProcess:
    """Run ``sleigh ARGS`` to completion; stdout and stderr as text."""
    return subprocess.run([*SLEIGH, *args], cwd=cwd, env=env or environment(cwd), text=True,
                          capture_output=True, timeout=timeout)


def foreground_signals() -> None:
    """SIGINT as in a terminal's foreground job (a test run in a background job, e.g.
    ``pytest &`` in a script, inherits SIGINT ignored, and Python keeps it ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(*args: str, cwd: Path, env: dict[str, str] | None = None,
          stderr=subprocess.PIPE) -> subprocess.Popen:
    """Start ``sleigh ARGS`` as the leader of a new session (its own process group)."""
    return subprocess.Popen([*SLEIGH, *args], cwd=cwd, env=env or environment(cwd), text=True,
                            stdout=subprocess.PIPE, stderr=stderr, start_new_session=True,
                            preexec_fn=foreground_signals)


def session_processes(sid: int) -> list[str]:
    """``ps`` lines of the live (not zombie) processes of session ``sid``."""
    # ps without the sanitizer runtime that ./build.sh sanitize preloads (ps deadlocks in it).
    clean = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}
    out = subprocess.run(["ps", "-eo", "pid=,sid=,stat=,args="], capture_output=True, text=True,
                         check=True, env=clean, timeout=30).stdout
    lines = []
    for line in out.splitlines():
        fields = line.split(None, 3)
        if len(fields) >= 3 and fields[1] == str(sid) and not fields[2].startswith("Z"):
            lines.append(line.strip())
    return lines


def wait_for_no_orphans(sid: int, timeout: float = 5.0) -> list[str]:
    """The processes of session ``sid`` still alive after ``timeout`` s (empty: none)."""
    deadline = time.monotonic() + timeout
    while True:
        alive = session_processes(sid)
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.05)


def communicate_or_explain(proc: subprocess.Popen, timeout: float) -> tuple[str, str]:
    """``proc.communicate(timeout)``; if it does not end in time, an AssertionError that
    says what was left: whether ``proc`` itself had exited (a descendant holding its
    stdout/stderr open) or not, the session's processes, and -- when ``proc`` still runs
    under ``PYTHONFAULTHANDLER=1`` -- the Python stacks of its threads (SIGABRT)."""
    try:
        return proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        pass
    left = session_processes(proc.pid)
    running = proc.poll() is None
    if running:
        proc.send_signal(signal.SIGABRT)
    try:
        _, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        err = "(no standard error: it is still held open)"
    raise AssertionError(f"not ended {timeout:g} s after the signal; the process "
                         f"{'still ran' if running else 'had exited'}; its session held:\n"
                         + "\n".join(left) + f"\nstandard error:\n{err}")


def kill_session(sid: int) -> None:
    """SIGKILL what is left of a session the test started (cleanup after a failure)."""
    for line in session_processes(sid):
        try:
            os.kill(int(line.split()[0]), signal.SIGKILL)
        except ProcessLookupError:
            pass


def data_lines(path: Path) -> int:
    """Complete data lines of a sweep CSV or journal (0 if it does not exist)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return 0
    return sum(1 for line in text.splitlines(keepends=True)  # not the mark, nor the header
               if line.endswith("\n") and not line.startswith(("#", "A,")))


def wait_until(condition, timeout: float = 60.0, step: float = 0.02) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(step)
    return False


def rewrite_fmu(source: Path, target: Path, *, guid: str | None = None,
                comment: str | None = None) -> Path:
    """A copy of the FMU ``source`` with another GUID in its model description (the binary
    then refuses to instantiate) or only another zip comment (same behaviour, other bytes)."""
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if guid is not None and item.filename == "modelDescription.xml":
                data = re.sub(rb'guid="[^"]*"', f'guid="{guid}"'.encode(), data, count=1)
            zout.writestr(item, data)
        zout.comment = (comment or "").encode()
    return target
