"""`sleigh system` in real processes: libcosim runs in a child process, so that its abort
on an initialisation error (a C++ exception: SIGABRT, rc 134 before) is one line and exit
2, and SIGTERM/SIGINT during its C call end the command at once (143/130, as every other
command) with no process left; a failing fmpy run leaves no temporary folder."""
from __future__ import annotations

import os
import signal
import time

import pytest

from helpers import archives
from helpers.processes import (environment, kill_session, session_processes, sleigh, start,
                               wait_for_no_orphans)

pytestmark = pytest.mark.skipif(bool(os.environ.get("SLEIGH_SANITIZED")),
                                reason="libcosim itself is not built for the sanitizers")


def _overflowing_headings(tmp_path):
    """heading_before = -1e308, heading_after = 1e308: each inside its declared range (none),
    together refused by the controller when libcosim sets them (a cosim::error it does not
    catch)."""
    def edit(text):
        text = archives.set_binding(text, "controller", "heading_before", "Real", "-1e308")
        return archives.set_binding(text, "controller", "heading_after", "Real", "1e308")
    return archives.turn_ssp(tmp_path / "headings.ssp", ssd=archives.turn_ssd(edit))


def test_a_libcosim_initialisation_error_is_one_line_not_an_abort(tmp_path):
    ssp = _overflowing_headings(tmp_path)
    env = environment(tmp_path)
    done = sleigh("system", "--ssp", str(ssp), "--master", "libcosim", cwd=tmp_path, env=env)
    assert done.returncode == 2, done.stderr
    assert done.stderr.splitlines() == [
        f"sleigh system: error: libcosim failed on {ssp}: Model error: "
        "fmi2SetReal: heading_after - heading_before times the period 2 pi / forcing_frequency "
        "overflows (the libcosim process was killed by SIGABRT)"]
    assert list((tmp_path / "scratch").iterdir()) == []


def test_a_failing_fmpy_run_leaves_no_temporary_folder(tmp_path):
    """fmpy's simulate_ssp unpacked the archive and each FMU into mkdtemp() folders and
    left them when a call failed (three folders a run)."""
    ssp = _overflowing_headings(tmp_path)
    done = sleigh("system", "--ssp", str(ssp), "--master", "fmpy", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.splitlines() == [
        f"sleigh system: error: fmpy's simulate_ssp failed on {ssp}: "
        "fmi2SetReal failed with status 3 (error)."]
    assert list((tmp_path / "scratch").iterdir()) == []


@pytest.mark.parametrize("signum, status, word", [(signal.SIGTERM, 143, "terminated"),
                                                  (signal.SIGINT, 130, "interrupted")])
def test_a_signal_stops_libcosim_at_once(signum, status, word, tmp_path):
    """A 20 000 s turn (400 000 libcosim steps, tens of seconds): the signal arrives while
    libcosim is inside its C stepping call."""
    ssd = archives.turn_ssd(lambda text: archives.set_experiment(text, stopTime="20000.0"))
    ssp = archives.turn_ssp(tmp_path / "long.ssp", ssd=ssd)
    process = start("system", "--ssp", str(ssp), "--master", "libcosim", cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not any("cosim_child" in line for line in session_processes(process.pid)):
            assert process.poll() is None and time.monotonic() < deadline, process.stderr.read()
            time.sleep(0.1)
        time.sleep(2.0)  # past loading: in execution.step
        assert process.poll() is None
        sent = time.monotonic()
        if signum == signal.SIGINT:
            os.killpg(process.pid, signum)  # as a terminal's Ctrl-C: the whole group
        else:
            os.kill(process.pid, signum)  # the command only: it must stop its child
        _, err = process.communicate(timeout=10)
        assert time.monotonic() - sent < 5.0
        assert process.returncode == status
        assert err.splitlines() == [f"sleigh system: {word}"]
        assert wait_for_no_orphans(process.pid) == []
        assert list((tmp_path / "scratch").iterdir()) == []
    finally:
        kill_session(process.pid)
