"""The atomic writer under real signals: whenever SIGINT or SIGTERM arrives, the folder
holds the last complete set of files and no temporary (the CI run of stop 22 found a
temporary left by a signal that arrived while the temporaries were being created)."""
from __future__ import annotations

import random
import signal
import subprocess
import sys

from harness.fileio import atomic_write_text, is_temporary
from helpers.paths import ROOT
from helpers.processes import environment, foreground_signals

LOOP = ROOT / "tests" / "helpers" / "atomic_writer_loop.py"


def test_signals_at_random_moments_leave_one_complete_set_and_no_temporary(tmp_path):
    rng = random.Random(20261220)
    env = environment(tmp_path)
    for attempt in range(24):
        folder = tmp_path / f"run{attempt}"
        folder.mkdir()
        # SIGINT as in a terminal's foreground job, even when the suite runs in a background one
        child = subprocess.Popen([sys.executable, str(LOOP), str(folder)], env=env, text=True,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 preexec_fn=foreground_signals)
        try:
            assert child.stdout.readline() == "ready\n"
            # A few hundred commits in at most 30 ms: the signal lands anywhere in the cycle.
            subprocess.run(["sleep", f"{rng.uniform(0.0, 0.03):.4f}"], check=True)
            child.send_signal(signal.SIGINT if attempt % 2 else signal.SIGTERM)
            _, err = child.communicate(timeout=30)
        finally:
            if child.poll() is None:
                child.kill()
        assert child.returncode == 130, err
        names = sorted(p.name for p in folder.iterdir())
        assert not [n for n in names if is_temporary(n)], (attempt, names)
        assert names == [f"file{k}.txt" for k in range(4)]
        contents = {(folder / n).read_text() for n in names}
        assert len(contents) == 1, (attempt, contents)  # one set, never a mix of two


def test_an_existing_file_is_replaced_whole(tmp_path):
    path = tmp_path / "a.txt"
    path.write_text("old")
    atomic_write_text(path, "new")
    assert path.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
