"""The controller FMU's waypoints (waypoint_count <= 64 of waypoint_x, waypoint_y; FMI 3.0
arrays, FMI 2.0 scalars name[1] .. name[64]; acceptance_radius; the output waypoints_reached)
through fmpy against the independent reference of tests/helpers/waypoint_reference.py (the
definition of docs/scenarios.md), on a prescribed motion; bad counts and indices refused with
one message; an FMU state taken mid-run and serialised carries the waypoint state."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract

from helpers.controller_host import ERROR, VR, assert_refused_in_one_message, make_controller, status_of
from helpers.controller_host3 import Host3
from helpers.paths import CONTROLLER_FMU3_PATH
from helpers.waypoint_reference import WaypointReference

STEP, DURATION, KP, KD, B, RADIUS, LIMIT = 0.05, 62.0, 0.12, 0.6, 0.35, 1.0, 0.1
PERIOD = 2.0 * math.pi
N_MAX = 64
WAYPOINT_VR3 = {"waypoint_x": 42, "waypoint_y": 43}
FMI2_X = [300 + i for i in range(N_MAX)]
FMI2_Y = [400 + i for i in range(N_MAX)]


def motion(t: float) -> tuple[float, float, float, float, float]:
    """theta, omega, x, y, u of a prescribed motion (a drifting, wobbling heading; a path
    from the origin), rad, rad/s, m, m, m/s."""
    theta = 0.3 * math.sin(0.9 * t) + 0.02 * t
    omega = 0.27 * math.cos(0.9 * t) + 0.02
    x = 0.2 * t + 0.1 * math.sin(t)
    y = 2.0 * math.sin(0.03 * t) + 0.05 * math.cos(1.1 * t) - 0.05
    u = 0.2 + 0.05 * math.sin(1.7 * t)
    return theta, omega, x, y, u


#: Waypoints on the period-mean path (the first two, one passed twice within the radius so
#: two are reached at one point), one never reached (the bearing stays in force).
WAYPOINTS = [(3.0, 1.5), (6.0, 2.0), (6.0, 2.0), (12.0, 2.5), (40.0, -5.0)]
#: All reached, then T_I = 0 and theta_r held.
REACHED_ALL = [(3.0, 1.5), (6.0, 2.0)]


def _grid() -> np.ndarray:
    return np.round(np.arange(0.0, DURATION + 0.5 * STEP, STEP), 12)


def _fmi2(waypoints, count=None):
    host = make_controller(initialize=False, stop_time=DURATION)
    host.fmu.setupExperiment(startTime=0.0, stopTime=DURATION)
    host.fmu.enterInitializationMode()
    host.set(law=2, kp=KP, kd=KD, torque_limit=LIMIT, communication_step=STEP,
             acceptance_radius=RADIUS, wheel_offset=B,
             waypoint_count=len(waypoints) if count is None else count)
    xs = [p[0] for p in waypoints] + [99.0] * (N_MAX - len(waypoints))
    ys = [p[1] for p in waypoints] + [-99.0] * (N_MAX - len(waypoints))
    host.fmu.setReal(FMI2_X + FMI2_Y, xs + ys)
    host.fmu.exitInitializationMode()
    return host


def _inputs(fmu_set, t):
    theta, omega, x, y, u = motion(t)
    fmu_set([VR["theta"], VR["omega"], VR["x"], VR["y"], VR["u"]], [theta, omega, x, y, u])


def _check(point, got, t):
    heading, theta_r, theta_bar, x_bar, y_bar, reached = got
    assert reached == point.reached, t
    assert x_bar == pytest.approx(point.x_mean, rel=1e-12, abs=1e-12), t
    assert y_bar == pytest.approx(point.y_mean, rel=1e-12, abs=1e-12), t
    assert theta_bar == pytest.approx(point.theta_mean, rel=1e-12, abs=1e-12), t
    assert theta_r == pytest.approx(point.theta_reference, rel=1e-11, abs=1e-11), t
    assert heading == pytest.approx(point.heading_torque, rel=1e-10, abs=1e-13), t


OUT = ["heading_torque", "theta_reference", "theta_mean", "x_mean", "y_mean"]


@pytest.mark.parametrize("waypoints", [WAYPOINTS, REACHED_ALL], ids=["one-left", "all"])
def test_fmi2_waypoints_are_the_definition(waypoints):
    reference = WaypointReference(waypoints, RADIUS, KP, KD, PERIOD, B, LIMIT)
    host = _fmi2(waypoints)
    grid = _grid()
    times = []
    try:
        for t, t_next in zip(grid, grid[1:]):
            _inputs(host.fmu.setReal, t)
            point = reference.point(t, *motion(t))
            got = host.get(*OUT) + [host.fmu.getInteger([VR["waypoints_reached"]])[0]]
            _check(point, got, t)
            if len(times) < point.reached:
                times += [t] * (point.reached - len(times))
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
    finally:
        host.free()
    # The run reaches what it should: two at one point in the first case, every one in the
    # second (then T_I = 0 with theta_r held: checked above point by point).
    if waypoints is WAYPOINTS:
        assert len(times) == 4 and times[1] == times[2], times
    else:
        assert len(times) == 2 and point.heading_torque == 0.0


def test_fmi3_waypoint_arrays_are_the_definition(tmp_path):
    host = Host3(extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path)), initialize=False)
    fmu = host.fmu
    reference = WaypointReference(WAYPOINTS, RADIUS, KP, KD, PERIOD, B, LIMIT)
    n = len(WAYPOINTS)
    try:
        fmu.enterInitializationMode(startTime=0.0, stopTime=DURATION)
        fmu.setInt32([VR["law"], VR["waypoint_count"]], [2, n])
        fmu.setFloat64([VR[k] for k in ("kp", "kd", "torque_limit", "communication_step",
                                        "acceptance_radius", "wheel_offset")],
                       [KP, KD, LIMIT, STEP, RADIUS, B])
        xs = [p[0] for p in WAYPOINTS] + [0.0] * (N_MAX - n)
        ys = [p[1] for p in WAYPOINTS] + [0.0] * (N_MAX - n)
        fmu.setFloat64([WAYPOINT_VR3["waypoint_x"], WAYPOINT_VR3["waypoint_y"]], xs + ys)
        assert list(fmu.getFloat64([WAYPOINT_VR3["waypoint_y"]], nValues=N_MAX)) == ys
        fmu.exitInitializationMode()
        grid = _grid()[: 701]
        for t, t_next in zip(grid, grid[1:]):
            _inputs(fmu.setFloat64, t)
            point = reference.point(t, *motion(t))
            got = list(fmu.getFloat64([VR[k] for k in OUT])) + [
                fmu.getInt32([VR["waypoints_reached"]])[0]]
            _check(point, got, t)
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        assert point.reached == 3
        host.expect("fmi3GetFloat64 waypoint_x with 16 values",
                    lambda: fmu.getFloat64([WAYPOINT_VR3["waypoint_x"]], nValues=16),
                    "nValues = 16", "hold 64")
        host.expect("fmi3GetFloat64 an FMI 2.0 element reference",
                    lambda: fmu.getFloat64([363]), "no Float64 variable", "363")
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_a_serialised_state_carries_the_waypoints():
    """Run to 40 s (one waypoint reached), serialise, run on to 60 s; a new instance
    deserialised from the bytes gives the same outputs, bit for bit, from 40 s on."""
    grid = _grid()
    host, other = _fmi2(WAYPOINTS), _fmi2(WAYPOINTS)
    try:
        runs = {}
        for t, t_next in zip(grid, grid[1:]):
            if t == 40.0:
                blob = host.fmu.serializeFMUstate(host.fmu.getFMUstate())
                other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(blob))
            if t > 60.0:
                break
            for name, h in (("a", host), ("b", other)) if t >= 40.0 else (("a", host),):
                _inputs(h.fmu.setReal, t)
                runs.setdefault(name, []).append(
                    h.get(*OUT) + [h.fmu.getInteger([VR["waypoints_reached"]])[0]])
                h.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        a, b = runs["a"][-len(runs["b"]):], runs["b"]
        assert a == b and a[0][-1] >= 1
    finally:
        host.free()
        other.free()


@pytest.mark.parametrize("case, call, words", [
    ("waypoint_count 65", lambda f: f.setInteger([VR["waypoint_count"]], [65]),
     ("waypoint_count must be an integer 0 .. 64", "got 65")),
    ("waypoint_count -1", lambda f: f.setInteger([VR["waypoint_count"]], [-1]),
     ("waypoint_count must be an integer 0 .. 64",)),
    ("waypoint_x[65]", lambda f: f.setReal([364], [1.0]), ("no Real variable", "364")),
    ("waypoint_y[0]", lambda f: f.getReal([399]), ("no Real variable", "399")),
    ("waypoint_y[65]", lambda f: f.getReal([464]), ("no Real variable", "464")),
    ("acceptance_radius 0", lambda f: f.setReal([VR["acceptance_radius"]], [0.0]),
     ("acceptance_radius must be finite and > 0",)),
    ("waypoints_reached set", lambda f: f.setInteger([VR["waypoints_reached"]], [1]),
     ("waypoints_reached", "output")),
    ("waypoints_reached before initialization", lambda f: f.getInteger([VR["waypoints_reached"]]),
     ("waypoints_reached", "initialization")),
], ids=lambda v: v if isinstance(v, str) else "")
def test_fmi2_bad_counts_and_indices_are_refused(case, call, words):
    assert_refused_in_one_message(call, words, initialized="before" not in case)


@pytest.mark.parametrize("settings, words", [
    ({"law": 1}, "waypoint_count > 0 needs law 2"),
    ({"law": 2, "schedule_count": 2}, "cannot both be > 0"),
    ({"law": 2, "bad_x": math.nan}, "waypoint_x must be finite"),
])
def test_bad_waypoint_settings_are_refused_at_initialization(settings, words):
    """Each refused with waypoint_count 3; with 0 no waypoint is used, so all are valid."""
    for count, refused in ((3, True), (0, False)):
        host = make_controller(initialize=False)
        try:
            host.fmu.setupExperiment(startTime=0.0)
            host.fmu.enterInitializationMode()
            host.set(law=settings["law"], waypoint_count=count,
                     schedule_count=settings.get("schedule_count", 0))
            host.fmu.setReal([302], [settings.get("bad_x", 1.0)])
            host.log.clear()
            status = status_of(host.fmu.exitInitializationMode)
            assert (status == ERROR) == refused, (settings, count)
            if refused:
                assert words in host.log[0].message, host.log
        finally:
            host.free()
