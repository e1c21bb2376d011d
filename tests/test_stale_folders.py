"""The temporary folders of a killed process do not stay for good (real processes, real
SIGKILL): every folder the harness makes is named ``sleigh-KIND-PID-XXXX``, and the next
command removes those of processes that are gone, whatever their kind, and leaves those of
live processes alone."""
from __future__ import annotations

import os
import signal
import subprocess
import sys

from harness.fmu.plant import TEMPORARY_PREFIXES
from helpers.paths import ROOT, SSP_PATH
from helpers.processes import environment, kill_session, sleigh, start, wait_until


def _folders(scratch, prefix: str) -> list[str]:
    return sorted(p.name for p in scratch.glob(prefix + "*") if p.is_dir())


def _killed(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    kill_session(proc.pid)


def test_the_folders_of_killed_processes_are_removed_by_the_next_command(tmp_path):
    env = environment(tmp_path)
    scratch = tmp_path / "scratch"
    # Both at once (each one's first folder removes the folders of dead processes): a plant
    # and the native master's controller held open, and an SSP run of the harness master
    # (the archive's folder and one per component) while it steps; then SIGKILL to both.
    holder = subprocess.Popen([sys.executable, "-m", "helpers.hold_folders"], cwd=ROOT / "tests",
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              start_new_session=True)
    system = start("system", "--ssp", str(SSP_PATH), "--master", "harness", "--step", "0.002",
                   cwd=tmp_path, env=env)
    try:
        assert holder.stdout.readline() == "ready\n", holder.stderr.read()
        assert wait_until(lambda: len(_folders(scratch, "sleigh-ssp-")) == 2, 60), system.stderr
    finally:
        _killed(holder)
        _killed(system)
    left = {prefix: _folders(scratch, prefix) for prefix in TEMPORARY_PREFIXES}
    print("left by SIGKILL:", left)
    for prefix, pid in (("sleigh-fmu-", holder.pid), ("sleigh-ctrl-", holder.pid),
                        ("sleigh-system-", system.pid), ("sleigh-ssp-", system.pid)):
        assert left[prefix] and all(name.startswith(f"{prefix}{pid}-") for name in left[prefix]), (
            prefix, left)
    # A folder of a live process (this one) of every kind stays.
    live = [scratch / f"{prefix}{os.getpid()}-live" for prefix in TEMPORARY_PREFIXES]
    for folder in live:
        folder.mkdir()
        (folder / "in-use").write_text("")
    done = sleigh("turn", "--duration", "20", "--turn-time", "10", cwd=tmp_path, env=env)
    assert done.returncode == 0, done.stderr
    after = {prefix: _folders(scratch, prefix) for prefix in TEMPORARY_PREFIXES}
    assert after == {prefix: [f"{prefix}{os.getpid()}-live"] for prefix in TEMPORARY_PREFIXES}, after
    assert all((folder / "in-use").is_file() for folder in live)
