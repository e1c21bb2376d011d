"""The turn as an SSP system (dist/SleighTurn.ssp): the archive against the SSP 1.0.1
schemas, and every master against an independent one:

* the harness master (Gauss-Seidel, the controller FMU's output derivatives passed to the
  plant) against `sleigh turn` (the Python controllers): theta_mean over the whole run;
* the harness master in libcosim's exchange order (Jacobi, zero-order hold) against
  libcosim running the archive alone: every recorded signal;
* fmpy's simulate_ssp against the harness master's Jacobi;
* libcosim's settling time and final heading against `sleigh turn`'s.

The archive under test is written from the FMUs under test (SLEIGH_FMU, SLEIGH_CTRL_FMU:
the sanitizer builds under ./build.sh sanitize)."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from harness.simulation.turn import TurnConfig, run_turn
from harness.system.masters import run_fmpy, run_harness, run_libcosim, turn_metrics
from harness.system.turn import write_turn_ssp
from helpers.paths import CONTROLLER_FMU_PATH, FMU_PATH, ROOT, SSP_PATH, SSP_SCHEMA_DIR

SANITIZED = bool(os.environ.get("SLEIGH_SANITIZED"))
no_libcosim_under_sanitizers = pytest.mark.skipif(
    SANITIZED, reason="libcosim itself is not built for the sanitizers")


@pytest.fixture(scope="module")
def ssp(tmp_path_factory) -> Path:
    return write_turn_ssp(tmp_path_factory.mktemp("ssp") / "SleighTurn.ssp", FMU_PATH,
                          CONTROLLER_FMU_PATH)


@pytest.fixture(scope="module")
def turn():
    return run_turn(TurnConfig(fmu_path=FMU_PATH), engine="python")  # the Python controllers


@pytest.fixture(scope="module")
def jacobi(ssp):
    return run_harness(ssp, exchange="jacobi")


def _validate(ssd: bytes, schema_dir: Path) -> None:
    from lxml import etree

    schema = etree.XMLSchema(etree.parse(str(schema_dir / "SystemStructureDescription.xsd")))
    document = etree.fromstring(ssd)
    assert schema.validate(document), str(schema.error_log)


@pytest.mark.skipif(not SSP_SCHEMA_DIR.is_dir(), reason=f"{SSP_SCHEMA_DIR} is not here")
def test_the_archive_validates_against_the_ssp_1_0_1_schemas():
    with zipfile.ZipFile(SSP_PATH) as archive:
        names = set(archive.namelist())
        ssd = archive.read("SystemStructure.ssd")
    assert names == {"SystemStructure.ssd", "resources/ChaplyginSleigh.fmu",
                     "resources/SleighController.fmu"}
    _validate(ssd, SSP_SCHEMA_DIR)


def test_the_archive_validates_against_fmpys_copy_of_the_schemas():
    import fmpy.ssp

    with zipfile.ZipFile(SSP_PATH) as archive:
        _validate(archive.read("SystemStructure.ssd"), Path(fmpy.ssp.__file__).parent / "schema")


@pytest.mark.skipif(SANITIZED, reason="dist/ holds the regular build")
def test_the_shipped_archive_is_up_to_date(tmp_path):
    fresh = write_turn_ssp(tmp_path / "SleighTurn.ssp", ROOT / "dist" / "ChaplyginSleigh.fmu",
                           ROOT / "dist" / "SleighController.fmu")
    assert fresh.read_bytes() == SSP_PATH.read_bytes()


def test_harness_master_with_derivatives_is_sleigh_turn(ssp, turn):
    """Same grid, same arithmetic: theta_mean agrees over the whole run (issue: <= 1e-6)."""
    run = run_harness(ssp, derivatives=True, exchange="gauss-seidel")
    assert np.array_equal(run.time, turn.time)
    difference = np.max(np.abs(run.signals["controller.theta_mean"] - turn.theta_mean))
    theta = np.max(np.abs(run.signals["plant.theta"] - turn.theta))
    print(f"harness master (Gauss-Seidel, derivatives) vs sleigh turn: max |d theta_mean| "
          f"{difference:.3g} rad, max |d theta| {theta:.3g} rad")
    assert difference <= 1e-10 and theta <= 1e-10
    metrics = turn_metrics(run)
    assert metrics["settling_time"] == pytest.approx(turn.settling_time, abs=1e-6)


@no_libcosim_under_sanitizers
def test_libcosim_runs_the_archive_alone_like_the_harness_jacobi_master(ssp, jacobi):
    """Both exchange the Jacobi way (step, then transfer the outputs; inputs held)."""
    cosim = run_libcosim(ssp)
    assert np.max(np.abs(cosim.time - jacobi.time)) < 1e-12
    worst = {name: float(np.max(np.abs(cosim.signals[name] - jacobi.signals[name])))
             for name in jacobi.signals}
    print("libcosim vs harness master (Jacobi), max |difference|: "
          + ", ".join(f"{k} {v:.2g}" for k, v in worst.items()))
    assert max(worst.values()) <= 1e-9


@no_libcosim_under_sanitizers
def test_libcosim_settles_like_the_python_loop(ssp, turn):
    """Settling within 1 s of sleigh turn's 76.5 s; the final heading within 1e-3 rad of
    sleigh turn's (both end 3.2e-3 rad above pi/2 at 300 s: the integral loop is still
    converging inside its 2 % band)."""
    metrics = turn_metrics(run_libcosim(ssp))
    print(f"libcosim: settling {metrics['settling_time']:.4f} s (sleigh turn "
          f"{turn.settling_time:.4f} s), final theta_mean {metrics['heading_final']:.7f} rad "
          f"(sleigh turn {turn.heading_final:.7f}, pi/2 {math.pi / 2:.7f})")
    assert abs(metrics["settling_time"] - turn.settling_time) < 1.0
    assert abs(metrics["heading_final"] - turn.heading_final) < 1e-3
    assert abs(metrics["vnet"] - turn.vnet) < 1e-3


def test_fmpy_simulate_ssp_runs_the_archive_like_the_harness_jacobi_master(ssp, jacobi):
    run = run_fmpy(ssp)
    assert len(run.time) == len(jacobi.time)
    assert np.max(np.abs(run.time - jacobi.time)) < 1e-9
    # fmpy records the SSD's connectors only (no plant.phi_dot, and the turn's archive has no
    # controller.x_mean, y_mean connectors, nor the Integer waypoints_reached): every one of
    # them here.
    assert set(run.signals) == set(jacobi.signals) - {"plant.phi_dot", "controller.x_mean",
                                                      "controller.y_mean",
                                                      "controller.waypoints_reached"}
    worst = max(float(np.max(np.abs(run.signals[n] - jacobi.signals[n]))) for n in run.signals)
    print(f"fmpy simulate_ssp vs harness master (Jacobi): {worst:.2g}")
    assert worst <= 1e-9


def test_sleigh_system_cli(ssp, tmp_path, turn):
    done = subprocess.run([sys.executable, "-m", "harness", "system", "--ssp", str(ssp),
                           "--master", "harness", "--out", str(tmp_path), "--json"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["master"] == "harness" and result["derivatives"] is True
    assert result["heading_final"] == pytest.approx(turn.heading_final, abs=1e-10)
    assert (tmp_path / "system-harness.csv").read_text().startswith("time,")
    # An earlier result is kept without --overwrite: refused before any work, nothing changed.
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    again = subprocess.run([sys.executable, "-m", "harness", "system", "--ssp", str(ssp),
                            "--master", "harness", "--out", str(tmp_path)],
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and "--overwrite" in again.stderr, again.stderr
    assert len(again.stderr.strip().splitlines()) == 1
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    replaced = subprocess.run([sys.executable, "-m", "harness", "system", "--ssp", str(ssp),
                               "--master", "harness", "--out", str(tmp_path), "--overwrite"],
                              capture_output=True, text=True, timeout=300)
    assert replaced.returncode == 0, replaced.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["system-harness.csv",
                                                          "system-harness.json"]
    bad = subprocess.run([sys.executable, "-m", "harness", "system", "--ssp",
                          str(tmp_path / "missing.ssp")], capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 2 and bad.stdout == ""
    assert len(bad.stderr.strip().splitlines()) == 1 and "missing.ssp" in bad.stderr



def test_sleigh_system_defaults_to_the_packaged_archive_in_any_folder(tmp_path, turn):
    """Without --ssp, `sleigh system` runs the turn's archive packaged in harness/data/ (not
    dist/SleighTurn.ssp relative to the working folder), from a folder outside the tree."""
    from harness.system.turn import default_ssp_path

    packaged = default_ssp_path()
    assert packaged.parent == ROOT / "harness" / "data"
    assert packaged.read_bytes() == SSP_PATH.read_bytes()
    done = subprocess.run([sys.executable, "-m", "harness", "system", "--json"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["heading_final"] == pytest.approx(turn.heading_final,
                                                                     abs=1e-10)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("master", ["harness", "libcosim", "fmpy"])
def test_a_broken_component_is_one_line_and_exit_2(master, tmp_path, monkeypatch, capsys):
    """A controller FMU without binaries inside the archive: one line naming the problem,
    exit 2, no temporary folder left (libcosim: skipped under the sanitizers)."""
    import tempfile

    from harness.cli import main
    from helpers import broken_fmus

    if master == "libcosim" and SANITIZED:
        pytest.skip("libcosim itself is not built for the sanitizers")
    broken = broken_fmus.no_binaries(CONTROLLER_FMU_PATH, tmp_path)
    ssp = write_turn_ssp(tmp_path / "broken.ssp", FMU_PATH, broken)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    monkeypatch.setenv("TMPDIR", str(scratch))
    status = main(["system", "--ssp", str(ssp), "--master", master])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1 and err[0].startswith("sleigh system: error:"), err
    if master == "harness":
        assert list(scratch.iterdir()) == []


@no_libcosim_under_sanitizers
def test_every_master_side_by_side(ssp):
    """`sleigh system --master all`: one row per master with its cost per step, the Python
    loop's cost, and the agreements the closing note quotes."""
    from harness.system.compare import compare_masters

    result = compare_masters(ssp, repeats=1)
    masters = [(r["master"], r["exchange"], r["derivatives"]) for r in result["runs"]]
    assert masters == [("harness", "gauss-seidel", True), ("harness", "gauss-seidel", False),
                       ("harness", "jacobi", False), ("libcosim", "jacobi", False),
                       ("fmpy", "jacobi", False)]
    assert all(r["us_per_step"] > 0 for r in result["runs"])
    assert result["python_loop"]["us_per_step"] > 0
    a = result["agreements"]
    print({k: f"{v:.3g}" for k, v in a.items()},
          {f"{r['master']}/{r['exchange']}/{r['derivatives']}": round(r["us_per_step"], 2)
           for r in result["runs"]}, round(result["python_loop"]["us_per_step"], 2))
    assert a["harness_gauss_seidel_derivatives_vs_turn"] <= 1e-10
    assert a["harness_jacobi_vs_libcosim"] <= 1e-9 and a["fmpy_vs_harness_jacobi"] <= 1e-9
    # without the derivatives (zero-order hold; libcosim also delays by a step) theta_mean
    # departs from sleigh turn's by ~1e-2 rad during the transients
    assert a["harness_gauss_seidel_zoh_vs_turn"] > 1e-4 and a["libcosim_vs_turn"] > 1e-4


@pytest.mark.parametrize("step", [0.1, 0.02])
def test_harness_master_at_other_steps_is_sleigh_turn(ssp, step):
    """--step: the controller's communication_step follows the master's grid."""
    run = run_harness(ssp, step=step)
    turn = run_turn(TurnConfig(step=step, fmu_path=FMU_PATH), engine="python")
    assert np.max(np.abs(run.signals["controller.theta_mean"] - turn.theta_mean)) <= 1e-10


def test_a_failing_step_inside_the_native_harness_master_is_one_line(tmp_path):
    """K_I = 1e300 in the archive: the plant's fmi2DoStep discards at t = 0.05 inside the C
    loop; the run stops there and `sleigh system` says which component, call and time, with
    the FMU's own message, in one line (exit 2)."""
    ssp = write_turn_ssp(tmp_path / "wild.ssp", FMU_PATH, CONTROLLER_FMU_PATH,
                         TurnConfig(ki=1e300, duration=20.0, turn_time=10.0))
    done = subprocess.run([sys.executable, "-m", "harness", "system", "--ssp", str(ssp),
                           "--master", "harness"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stdout == "", done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert "plant: fmi2DoStep(t = 0.05, point 1) failed: " in lines[0]
    assert "derivatives became non-finite" in lines[0]
