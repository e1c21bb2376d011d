"""The wheel (issue 8): built from the repository, installed into a fresh venv outside it,
`sleigh` run from another directory gives the same JSON as in the repository, and the
packaged FMU and regression references are found without the source tree."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from helpers.paths import ROOT

pytestmark = pytest.mark.skipif(os.environ.get("SLEIGH_SANITIZED") == "1",
                                reason="packaging, not memory: not under ./build.sh sanitize")


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """bin/ of a fresh venv with the wheel installed (dependencies from pip's cache/registry).

    Installed by this interpreter's pip into the venv (``--python``: no pip of its own to
    bootstrap) without byte-compiling the ~540 MB of dependencies (``--no-compile``: Python
    compiles what the tests import when they import it); half the set-up time."""
    folder = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w",
                    str(folder / "dist"), str(ROOT)], check=True, capture_output=True)
    wheels = list((folder / "dist").glob("chaplygin_sleigh-*.whl"))
    assert len(wheels) == 1
    venv.create(folder / "venv", with_pip=False)
    bin_dir = folder / "venv" / "bin"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(bin_dir / "python"), "install",
                    "--quiet", "--no-compile", str(wheels[0])], check=True, capture_output=True)
    return bin_dir


def test_the_wheel_holds_every_module_and_the_package_data(installed):
    """Every harness module of the source tree is in the wheel (a folder without
    __init__.py is silently left out by setuptools' package discovery)."""
    import zipfile

    wheel = next((installed.parent.parent / "dist").glob("chaplygin_sleigh-*.whl"))
    # A platform-tagged wheel (root_is_pure = False) may keep the package under
    # NAME.data/purelib/ or NAME.data/platlib/; pip installs either into site-packages.
    names = {re.sub(r"^[^/]+\.data/(purelib|platlib)/", "", name)
             for name in zipfile.ZipFile(wheel).namelist()}
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "harness").rglob("*.py")}
    assert modules <= names, sorted(modules - names)
    for data in ("harness/data/ChaplyginSleigh.fmu", "harness/data/ChaplyginSleigh-fmi3.fmu",
                 "harness/data/SleighController.fmu", "harness/data/SleighController-fmi3.fmu",
                 "harness/data/SleighTurn.ssp", "harness/bench/c/turn_loop.c",
                 "harness/bench/c/shooting_loop.c", "harness/bench/c/bench_common.h",
                 "harness/bench/c/shooting_floor.c",
                 "harness/data/regression/turn.csv", "harness/data/regression/tolerances.json"):
        assert data in names, data


def _run(command: list[str], cwd: Path, **env: str) -> subprocess.CompletedProcess:
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("SLEIGH_FMU", "SLEIGH_FMU3", "PYTHONPATH")}
    environment.update(env)
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, env=environment)


def test_installed_wheel_gives_the_repository_json(installed, fmu_path, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = _run([str(installed / "python"), "-c", "import harness; print(harness.__file__)"],
                 elsewhere)
    assert where.returncode == 0 and not where.stdout.startswith(str(ROOT)), where
    in_repo = _run([sys.executable, "-m", "harness", "turn", "--fmu", str(fmu_path), "--json"],
                   ROOT)
    from_wheel = _run([str(installed / "sleigh"), "turn", "--fmu", str(fmu_path), "--json"],
                      elsewhere)
    assert from_wheel.returncode == 0, from_wheel.stderr
    assert json.loads(from_wheel.stdout) == json.loads(in_repo.stdout)
    packaged = _run([str(installed / "sleigh"), "turn", "--json"], elsewhere)
    assert json.loads(packaged.stdout) == json.loads(in_repo.stdout)
    regression = _run([str(installed / "sleigh"), "regression", "--scenario", "open_loop_A2",
                       "--json"], elsewhere)
    assert regression.returncode == 0 and json.loads(regression.stdout)["passed"], regression
    assert list(elsewhere.iterdir()) == []


def test_installed_wheel_runs_the_turn_on_the_native_engine(installed, tmp_path):
    """The wheel ships the native master and the controller FMU (issue 13): platform-tagged."""
    done = _run([str(installed / "sleigh"), "turn", "--duration", "20", "--turn-time", "10"],
                tmp_path, SLEIGH_CTRL_FMU="", SLEIGH_MASTER_LIB="")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1].split()[1] == "native"
    where = _run([str(installed / "python"), "-c", "import harness.native.master as m; "
                  "print(m.default_library_path())"], tmp_path)
    assert not where.stdout.startswith(str(ROOT)), where.stdout


def test_installed_wheel_reports_a_missing_fmu_in_one_line(installed, tmp_path):
    done = _run([str(installed / "sleigh"), "turn", "--json"], tmp_path,
                SLEIGH_FMU=str(tmp_path / "missing.fmu"))
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"sleigh turn: error: FMU not found: {tmp_path / 'missing.fmu'} (run ./build.sh to "
        "build it, or pass --fmu)"]


def test_installed_wheel_compiles_the_bench_c_loops(installed, tmp_path):
    """`sleigh bench` outside the tree: its C reference loops are package data of the wheel
    and compile there (with the system C compiler), not looked up in a source tree."""
    code = ("import sys, tempfile; from pathlib import Path; import harness.bench.closed_loop as s, "
            "harness.bench.sweep as w; print(s.C_SOURCE); "
            "[print(s.compile_reference_loop(c, Path(sys.argv[1]))) for c in (s.C_SOURCE, w.C_SOURCE)]; "
            "f = w.ShootingFloor(); print(f.binary.name, f.run([(10.0, 2.0)], 1).rows[0, 0]); f.close()")
    done = _run([str(installed / "python"), "-c", code, str(tmp_path)], tmp_path)
    assert done.returncode == 0, done.stderr
    source, *binaries, floor, converged = done.stdout.split()
    assert (floor, converged) == ("shooting_floor", "1.0")  # from the FMU's own sources/
    assert not source.startswith(str(ROOT)) and "site-packages" in source, source
    assert [Path(b).name for b in binaries] == ["turn_loop", "shooting_loop"]
    assert all(os.access(b, os.X_OK) for b in binaries)
