"""``sleigh run FILE --ssp OUT.ssp``: every shipped scenario whose laws the controller FMU
builds in becomes an SSP 1.0 archive that validates against the SSP schemas, carries the
FMUs' units on every connector, runs in OSP libcosim, and reproduces the scenario:

* libcosim against the harness's Jacobi master (zero-order hold, no derivatives, the same
  exchange) on the same archive: the same trajectory to round-off;
* the harness's Gauss-Seidel master with the controller's output derivatives on the
  archive against the Python engine of ``sleigh run`` on the same grid: the same period-mean
  heading at every point, which holds only when every law parameter, the amplitude solved on
  the [model] and the [plant] parameters were all exported.

Scenarios the controller FMU cannot run ([path], [plan] followers) are refused in one line.
"""
from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from harness.scenarios.spec import load_scenario
from harness.system.ssp import SSC, SSD, SSV
from helpers.paths import ROOT, SSP_SCHEMA_DIR
from helpers.exported import export_scenarios
from helpers.processes import environment, sleigh

SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV}
SANITIZED = bool(os.environ.get("SLEIGH_SANITIZED"))


def _exportable(path: Path) -> bool:
    scenario = load_scenario(path)
    return scenario.reference_path is None and scenario.plan is None


EXPORTABLE = [p for p in SCENARIOS if _exportable(p)]
FOLLOWERS = [p for p in SCENARIOS if not _exportable(p)]


@pytest.fixture(scope="module")
def archives(tmp_path_factory):
    """Every exportable scenario written by a real ``sleigh run --ssp`` process."""
    return export_scenarios(EXPORTABLE, tmp_path_factory.mktemp("exported"))


def test_every_shipped_scenario_is_exported_or_refused_in_one_line(archives, tmp_path):
    assert set(archives) == {p.stem for p in EXPORTABLE} and len(EXPORTABLE) >= 6
    for path in FOLLOWERS:
        done = sleigh("run", str(path), "--ssp", str(tmp_path / "x.ssp"), cwd=tmp_path)
        assert done.returncode == 2
        line, = done.stderr.strip().splitlines()
        assert "path follower" in line and path.name in line
        assert not (tmp_path / "x.ssp").exists()


@pytest.mark.skipif(not SSP_SCHEMA_DIR.is_dir(), reason=f"{SSP_SCHEMA_DIR} is not here")
def test_the_archives_validate_and_carry_every_law_parameter_with_units(archives):
    description = etree.XMLSchema(etree.parse(str(SSP_SCHEMA_DIR / "SystemStructureDescription.xsd")))
    values = etree.XMLSchema(etree.parse(str(SSP_SCHEMA_DIR / "SystemStructureParameterValues.xsd")))
    for name, archive in archives.items():
        with zipfile.ZipFile(archive) as z:
            assert sorted(z.namelist()) == ["SystemStructure.ssd", "resources/ChaplyginSleigh.fmu",
                                            "resources/SleighController.fmu"]
            ssd = etree.fromstring(z.read("SystemStructure.ssd"))
        assert description.validate(ssd), (name, str(description.error_log))
        for parameter_set in ssd.findall(".//ssv:ParameterSet", NS):
            assert values.validate(etree.ElementTree(parameter_set)), (name, str(values.error_log))
        for connector in ssd.findall(".//ssd:Connector", NS):
            assert connector.find("ssc:Real", NS).get("unit"), (name, connector.get("name"))
        bound = {p.get("name"): p[0].get("value") for p in ssd.findall(
            ".//ssd:Component[@name='controller']//ssv:Parameter", NS)}
        scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
        heading = scenario.heading
        assert float(bound["kp"]) == heading.kp and float(bound["ki"]) == heading.ki
        assert int(bound["law"]) == {"none": 0, "integral": 1, "pd": 2}[heading.law]
        assert float(bound["communication_step"]) == scenario.step
        assert float(bound["torque_noise"]) == scenario.torque_noise
        if heading.waypoints:
            assert int(bound["waypoint_count"]) == len(heading.waypoints)
        else:
            schedule = heading.reference or ((0.0, 0.0),)
            assert int(bound["schedule_count"]) == len(schedule)
            assert [float(bound[f"schedule_heading[{i + 1}]"]) for i in range(len(schedule))] == \
                [theta for _, theta in schedule]
        stop = float(ssd.find("ssd:DefaultExperiment", NS).get("stopTime"))
        assert stop == scenario.duration


def test_an_existing_archive_is_kept_without_overwrite(archives, tmp_path):
    path = EXPORTABLE[0]
    target = tmp_path / "kept.ssp"
    target.write_bytes(b"earlier")
    done = sleigh("run", str(path), "--ssp", str(target), cwd=tmp_path)
    assert done.returncode == 2 and "--overwrite" in done.stderr
    assert target.read_bytes() == b"earlier"
    done = sleigh("run", str(path), "--ssp", str(target), "--overwrite", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert target.read_bytes() == archives[path.stem].read_bytes()   # deterministic
    assert [p.name for p in tmp_path.iterdir() if p.name != "scratch"] == ["kept.ssp"]


@pytest.mark.skipif(SANITIZED, reason="libcosim's own binaries are not built with the sanitizers")
def test_libcosim_runs_every_archive_as_the_harness_jacobi_master_does(archives):
    from harness.system.masters import run_harness, run_libcosim

    for name, archive in archives.items():
        ours, theirs = run_harness(archive, exchange="jacobi"), run_libcosim(archive)
        assert np.array_equal(ours.time, theirs.time) or np.allclose(ours.time, theirs.time,
                                                                       rtol=0, atol=1e-9)
        for key in ("plant.theta", "plant.x", "controller.tau", "controller.theta_mean"):
            difference = np.max(np.abs(ours.signals[key] - theirs.signals[key]))
            assert difference <= 1e-9, (name, key, difference)
        # the controller's Integer output, recorded by both masters
        assert np.array_equal(ours.signals["controller.waypoints_reached"],
                              theirs.signals["controller.waypoints_reached"]), name
        if name == "square":
            assert ours.signals["controller.waypoints_reached"][-1] == 4


def test_the_archive_reproduces_the_scenario_on_the_python_engine(archives):
    """Gauss-Seidel with the controller's output derivatives (the Python engine's exchange) on
    the archive vs the scenario run by the Python engine on the same communication grid: the
    period-mean heading agrees at every point."""
    from harness.scenarios.run import prepare, run_scenario
    from harness.system.masters import run_harness

    for path in EXPORTABLE:
        scenario = load_scenario(path)
        run = run_harness(archives[path.stem])
        setup = prepare(scenario)
        setup.grid = run.time.copy()
        result = run_scenario(scenario, setup)
        difference = np.max(np.abs(result.signals["theta_mean"] - run.signals["controller.theta_mean"]))
        assert difference <= 1e-9, (scenario.name, difference)


def test_sleigh_system_prints_the_metrics_of_sleigh_run(archives, tmp_path):
    """``sleigh system --ssp OUT.ssp --master harness --json``: the keys and values of
    ``sleigh run --json`` (the harness master runs the grid the controller FMU assumes)."""
    import json

    keys = ("name", "amplitude", "heading_final", "settling_time", "overshoot", "vnet_final",
            "peak_heading_torque", "waypoint_times", "energy")
    done = sleigh("run", *map(str, EXPORTABLE), "--out", str(tmp_path / "runs"), "--json",
                  cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr
    expected = {m["name"]: m for m in map(json.loads, done.stdout.splitlines())}
    for path in EXPORTABLE:
        name = load_scenario(path).name
        done = sleigh("system", "--ssp", str(archives[path.stem]), "--master", "harness",
                      "--json", cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        metrics = json.loads(done.stdout)
        assert list(metrics)[:len(keys)] == list(keys)
        for key in keys:
            want, got = expected[name][key], metrics[key]
            if isinstance(want, float):
                assert got == pytest.approx(want, rel=1e-9, abs=1e-12), (name, key)
            else:
                assert got == want, (name, key)



@pytest.mark.skipif(SANITIZED, reason="libcosim's own binaries are not built with the sanitizers")
def test_sleigh_system_compares_every_master_on_a_scenario_archive(archives, tmp_path):
    """``--master all`` on an archive of ``sleigh run --ssp`` (it assumed the turn's
    ``turn_time`` and the default plant): the Python loop of the C core runs the harness
    master's Gauss-Seidel grid with the archive's plant parameters (mismatch binds I = 1.5
    kg m^2 against the default 1.0), so the two agree to round-off; libcosim equals the Jacobi master."""
    import json

    done = sleigh("system", "--ssp", str(archives["mismatch"]), "--master", "all", "--repeats",
                  "1", "--json", cwd=tmp_path, env=environment(tmp_path), timeout=600)
    assert done.returncode == 0, done.stderr
    agreements = json.loads(done.stdout.splitlines()[-1])["agreements"]
    assert agreements["harness_gauss_seidel_derivatives_vs_turn"] <= 1e-9, agreements
    assert agreements["harness_jacobi_vs_libcosim"] <= 1e-9, agreements
