"""The controller FMU's period means theta_mean, x_mean, y_mean for every law (none,
integral, pd without waypoints), FMI 2.0 and 3.0 through fmpy, against the independent
reference of tests/helpers/waypoint_reference.py (the window integrals of the cubic Hermite
interpolant, docs/scenarios.md), on a prescribed motion; a serialised state of a law without
waypoints carries the windows of x and y."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract

from helpers.controller_host import VR, make_controller
from helpers.controller_host3 import Host3
from helpers.paths import CONTROLLER_FMU3_PATH
from helpers.waypoint_reference import WaypointReference
from test_controller_waypoints import B, PERIOD, motion

STEP, DURATION = 0.1, 10.0
MEANS = ["theta_mean", "x_mean", "y_mean"]
LAWS = {"none": 0, "integral": 1, "pd": 2}


def _grid() -> np.ndarray:
    return np.round(np.arange(0.0, DURATION + 0.5 * STEP, STEP), 12)


def _fmi2(law: int):
    host = make_controller(initialize=False, stop_time=DURATION)
    host.fmu.setupExperiment(startTime=0.0, stopTime=DURATION)
    host.fmu.enterInitializationMode()
    host.set(law=law, ki=0.003, kp=0.12, kd=0.6, communication_step=STEP, wheel_offset=B)
    host.fmu.exitInitializationMode()
    return host


def _set_motion(fmu_set, t):
    theta, omega, x, y, u = motion(t)
    fmu_set([VR["theta"], VR["omega"], VR["x"], VR["y"], VR["u"]], [theta, omega, x, y, u])


def _check(reference: WaypointReference, t: float, got) -> None:
    point = reference.point(t, *motion(t))
    for name, value, expected in zip(MEANS, got, (point.theta_mean, point.x_mean, point.y_mean)):
        assert value == pytest.approx(expected, rel=1e-12, abs=1e-12), (name, t)


@pytest.mark.parametrize("law", LAWS)
def test_fmi2_period_means_are_the_definition_for_every_law(law):
    reference = WaypointReference([], 1.0, 0.0, 0.0, PERIOD, B)
    host = _fmi2(LAWS[law])
    grid = _grid()
    try:
        for t, t_next in zip(grid, grid[1:]):
            _set_motion(host.fmu.setReal, t)
            got = host.get(*MEANS)
            _check(reference, t, got)
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        # the motion moved the sleigh: the means are not the former zeros
        assert abs(got[1]) > 1.0 and abs(got[2]) > 0.1, got
    finally:
        host.free()


def test_fmi3_period_means_are_the_definition_for_the_integral_law(tmp_path):
    host = Host3(extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path)), initialize=False)
    fmu = host.fmu
    reference = WaypointReference([], 1.0, 0.0, 0.0, PERIOD, B)
    try:
        fmu.enterInitializationMode(startTime=0.0, stopTime=DURATION)
        fmu.setInt32([VR["law"]], [1])
        fmu.setFloat64([VR["ki"], VR["communication_step"], VR["wheel_offset"]], [0.003, STEP, B])
        fmu.exitInitializationMode()
        grid = _grid()
        for t, t_next in zip(grid, grid[1:]):
            _set_motion(fmu.setFloat64, t)
            _check(reference, t, list(fmu.getFloat64([VR[k] for k in MEANS])))
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_a_serialised_state_carries_the_windows_of_x_and_y():
    """The integral law (no waypoints): serialise at 8 s, run on; a new instance
    deserialised from the bytes gives the same x_mean, y_mean, bit for bit."""
    grid = _grid()
    host, other = _fmi2(1), _fmi2(1)
    try:
        runs: dict[str, list] = {}
        for t, t_next in zip(grid, grid[1:]):
            if t == 8.0:
                blob = host.fmu.serializeFMUstate(host.fmu.getFMUstate())
                other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(blob))
            for name, h in (("a", host), ("b", other)) if t >= 8.0 else (("a", host),):
                _set_motion(h.fmu.setReal, t)
                runs.setdefault(name, []).append(h.get(*MEANS))
                h.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        a, b = runs["a"][-len(runs["b"]):], runs["b"]
        assert a == b and abs(b[0][1]) > 0.5
    finally:
        host.free()
        other.free()
