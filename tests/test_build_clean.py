"""``./build.sh clean`` says what it removes and removes the build outputs: build/, dist/
and the package data build_fmu copies into harness/data/ (FMUs, the native master, an
SSP), never a file git tracks there (the regression references) nor .venv.  Run on a
scratch git repository holding a copy of build.sh, not on the checkout under test."""
from __future__ import annotations

import shutil
import subprocess

import pytest

from helpers.paths import ROOT

BUILT = ["build/fmu/sleigh_model.o", "dist/ChaplyginSleigh.fmu", "dist/SleighTurn.ssp",
         "harness/data/ChaplyginSleigh.fmu", "harness/data/SleighController.fmu",
         "harness/data/sleigh_master.so", "harness/data/SleighTurn.ssp"]
KEPT = ["harness/data/regression/turn.csv", "harness/data/regression/tolerances.json",
        "harness/data/committed.fmu", ".venv/bin/python", "harness/data/notes.txt"]


def test_clean_removes_the_build_outputs_and_says_so(tmp_path):
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    repo = tmp_path / "repo"
    repo.mkdir()
    shutil.copy(ROOT / "build.sh", repo / "build.sh")
    for name in BUILT + KEPT:
        (repo / name).parent.mkdir(parents=True, exist_ok=True)
        (repo / name).write_text(name)
    git = ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@example.org"]
    subprocess.run([*git, "init", "-q"], check=True)
    subprocess.run([*git, "add", "build.sh", "harness/data/regression", "harness/data/committed.fmu"],
                   check=True)
    subprocess.run([*git, "commit", "-qm", "x"], check=True)
    done = subprocess.run(["bash", str(repo / "build.sh"), "clean"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "clean: removing build/ dist/ harness/data/ChaplyginSleigh.fmu "
        "harness/data/SleighController.fmu harness/data/sleigh_master.so "
        "harness/data/SleighTurn.ssp (.venv and the committed files of harness/data/ stay)"]
    assert [name for name in BUILT if (repo / name).exists()] == []
    assert not (repo / "build").exists() and not (repo / "dist").exists()
    assert [name for name in KEPT if not (repo / name).is_file()] == []
    again = subprocess.run(["bash", str(repo / "build.sh"), "clean"], capture_output=True,
                           text=True, timeout=60)
    assert again.returncode == 0 and again.stdout.startswith("clean: nothing to remove")
