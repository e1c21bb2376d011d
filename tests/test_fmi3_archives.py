"""``sleigh system --master harness`` runs SSP archives whose components are FMI 3.0 FMUs
(the plant's and the controller's FMI 3.0 builds): the native master steps them through
``fmi3`` calls, and an SSP binding ``waypoint_x[k]`` (the FMI 2.0 controller's scalar name)
sets element ``k`` of the FMI 3.0 array ``waypoint_x``.

The same archive with the FMI 2.0 builds, run without input derivatives (FMI 3.0 has none),
is the reference: the same C model on both sides, so every recorded signal is the same to
round-off, and so are the waypoint times."""
from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

from harness.system.masters import run_harness, system_metrics
from harness.system.turn import CONTROLLER_SOURCE, PLANT_SOURCE
from helpers.archives import SSD_NAME, turn_ssp, write_zip
from helpers.paths import (CONTROLLER_FMU3_PATH, CONTROLLER_FMU_PATH, FMU3_PATH, FMU_PATH, ROOT)
from helpers.exported import export_scenarios
from helpers.processes import environment, sleigh


def _with_fmi3(archive, target, ssd_edit=None):
    """``archive`` with its two FMUs replaced by their FMI 3.0 builds (and its SSD edited)."""
    with zipfile.ZipFile(archive) as source:
        entries = [(name, source.read(name)) for name in source.namelist()]
    replaced = {PLANT_SOURCE: FMU3_PATH.read_bytes(),
                CONTROLLER_SOURCE: CONTROLLER_FMU3_PATH.read_bytes()}
    edited = []
    for name, data in entries:
        data = replaced.get(name, data)
        if name == SSD_NAME and ssd_edit is not None:
            data = ssd_edit(data.decode()).encode()
        edited.append((name, data))
    return write_zip(target, edited)


@pytest.fixture(scope="module")
def square_archives(tmp_path_factory):
    out = tmp_path_factory.mktemp("fmi3")
    fmi2 = export_scenarios([ROOT / "scenarios" / "square.toml"], out)["square"]
    return fmi2, _with_fmi3(fmi2, out / "square-fmi3.ssp")


def _same_runs(fmi2_archive, fmi3_archive):
    ours, reference = run_harness(fmi3_archive), run_harness(fmi2_archive, derivatives=False)
    assert not ours.derivatives and set(ours.signals) == set(reference.signals)
    assert np.array_equal(ours.time, reference.time)
    for key in reference.signals:
        difference = float(np.max(np.abs(ours.signals[key] - reference.signals[key])))
        assert difference <= 1e-12, (key, difference)
    return ours, reference


def test_the_turn_of_fmi3_components_is_the_fmi2_turn_without_derivatives(tmp_path):
    fmi2 = turn_ssp(tmp_path / "turn.ssp", plant_fmu=FMU_PATH, controller_fmu=CONTROLLER_FMU_PATH)
    fmi3 = turn_ssp(tmp_path / "turn3.ssp", plant_fmu=FMU3_PATH,
                    controller_fmu=CONTROLLER_FMU3_PATH)
    ours, _ = _same_runs(fmi2, fmi3)
    assert abs(ours.signals["controller.theta_mean"][-1] - 0.5 * np.pi) < 0.05  # it turned


def test_indexed_bindings_set_the_fmi3_arrays_elements(square_archives):
    fmi2, fmi3 = square_archives
    ours, reference = _same_runs(fmi2, fmi3)
    times = system_metrics(ours)["waypoint_times"]
    assert len(times) == 4 and times == system_metrics(reference)["waypoint_times"]


def test_sleigh_system_prints_the_metrics_of_an_fmi3_archive(square_archives, tmp_path):
    done = sleigh("system", "--ssp", str(square_archives[1]), "--master", "harness", "--json",
                  cwd=tmp_path, env=environment(tmp_path), timeout=300)
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout.splitlines()[0])
    assert metrics["name"] == "square" and len(metrics["waypoint_times"]) == 4


def test_an_element_beyond_the_array_is_refused_in_one_line(square_archives, tmp_path):
    bad = _with_fmi3(square_archives[0], tmp_path / "beyond.ssp",
                     lambda ssd: ssd.replace('name="waypoint_x[1]"', 'name="waypoint_x[65]"', 1))
    done = sleigh("system", "--ssp", str(bad), "--master", "harness", cwd=tmp_path,
                  env=environment(tmp_path))
    assert done.returncode == 2, done.stdout + done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "waypoint_x[65]" in lines[0] and "no variable" in lines[0], lines


@pytest.mark.parametrize("master, named", [("libcosim", "libcosim"),
                                           ("fmpy", "fmpy's simulate_ssp"),
                                           ("all", "libcosim")])
def test_masters_of_fmi2_only_refuse_fmi3_components_in_one_line(square_archives, tmp_path,
                                                                    master, named):
    """libcosim's own error named the path, fmpy's a missing linux64 library."""
    done = sleigh("system", "--ssp", str(square_archives[1]), "--master", master, cwd=tmp_path,
                  env=environment(tmp_path))
    assert done.returncode == 2, done.stdout + done.stderr
    lines = done.stderr.strip().splitlines()
    assert lines == [f"sleigh system: error: {square_archives[1]}: {named} runs FMI 2.0 "
                     "components only, and plant, controller are FMI 3.0; use --master harness"]
