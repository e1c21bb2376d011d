"""Ecos, a third-party co-simulation engine with its own SSP reader (the ``ecospy`` wheel),
runs the archives of ``sleigh run --ssp``.  It is the check the FMI 2.0 controller's
indexed scalars (``waypoint_x[1]`` .. ``waypoint_x[64]``, ``schedule_time[k]``, under
``variableNamingConvention="structured"``) need beyond fmpy and libcosim:

* every indexed parameter the archive's parameter set binds is the value Ecos applied;
* with Ecos's fixed-step exchange, the plant's trajectory and the torque it was given are
  the harness's Jacobi master's on the same archive to round-off;
* the waypoints Ecos's controller instance counts (its Integer output
  ``waypoints_reached``) are reached at the times ``sleigh system`` reports.

Ecos reads an instance's outputs after its inputs were set, so its ``controller::tau``
after a step already sees the plant's new state (the controller's outputs depend on its
inputs); the torque the plant was given is its ``plant::tau``, which is compared."""
from __future__ import annotations

import os

import numpy as np
import pytest
from lxml import etree

from harness.system.masters import run_harness, system_metrics
from harness.system.ssp import SSD, SSV
from helpers import ecos
from helpers.paths import ROOT
from helpers.exported import export_scenarios

pytestmark = [
    pytest.mark.skipif(bool(os.environ.get("SLEIGH_SANITIZED")),
                       reason="Ecos's own binaries are not built with the sanitizers"),
    pytest.mark.skipif(not ecos.available()[0], reason=ecos.available()[1]),
]

STEP = 0.05  # s: the scenarios' communication step
SCENARIOS = ["square", "pd-turn"]  # 4 waypoints; a reference schedule of 2 steps


@pytest.fixture(scope="module")
def archives(tmp_path_factory):
    return export_scenarios([ROOT / "scenarios" / f"{name}.toml" for name in SCENARIOS],
                            tmp_path_factory.mktemp("ecos"))


def _bound_parameters(archive) -> tuple[str, float, dict[str, float]]:
    """(the parameter set's name, the stop time, the controller's indexed values)."""
    import zipfile

    with zipfile.ZipFile(archive) as ssp:
        root = etree.fromstring(ssp.read("SystemStructure.ssd"))
    experiment = root.find(f"{{{SSD}}}DefaultExperiment")
    stop = float(experiment.get("stopTime"))
    controller = next(c for c in root.iter(f"{{{SSD}}}Component") if c.get("name") == "controller")
    parameter_set = next(controller.iter(f"{{{SSV}}}ParameterSet"))
    indexed = {}
    for parameter in parameter_set.iter(f"{{{SSV}}}Parameter"):
        if "[" in parameter.get("name"):
            value = next(iter(parameter))
            indexed[parameter.get("name")] = float(value.get("value"))
    return parameter_set.get("name"), stop, indexed


@pytest.mark.parametrize("name", SCENARIOS)
def test_ecos_runs_the_archive_as_the_harness_jacobi_master_does(archives, name):
    archive = archives[name]
    parameter_set, stop, indexed = _bound_parameters(archive)
    assert len(indexed) >= 4, indexed  # the test would prove nothing without indexed names
    reals = ["plant::theta", "plant::x", "plant::y", "plant::tau",
             *(f"controller::{k}" for k in indexed)]
    time, values = ecos.run(archive, parameter_set, STEP, stop, reals,
                            ["controller::waypoints_reached"])
    for key, expected in indexed.items():
        assert np.all(values[f"controller::{key}"] == expected), key

    ours = run_harness(archive, exchange="jacobi")
    assert time.shape == ours.time.shape
    assert np.max(np.abs(time - ours.time)) <= 1e-9
    for theirs, mine in (("plant::theta", "plant.theta"), ("plant::x", "plant.x"),
                         ("plant::y", "plant.y"), ("plant::tau", "controller.tau")):
        difference = np.max(np.abs(values[theirs] - ours.signals[mine]))
        assert difference <= 1e-9, (name, theirs, difference)

    reached = values["controller::waypoints_reached"]
    expected_times = system_metrics(ours)["waypoint_times"]
    ecos_times = [float(time[np.argmax(reached >= k)]) for k in range(1, int(reached[-1]) + 1)]
    assert len(expected_times) == (4 if name == "square" else 0)
    assert ecos_times == pytest.approx(expected_times, abs=1e-9)
