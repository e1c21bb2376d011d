"""The controller FMU's reference schedule (schedule_count steps of schedule_time,
schedule_heading; FMI 3.0 arrays, FMI 2.0 scalars name[1] .. name[16]) through fmpy against
the definition (docs/scenarios.md: theta_r = theta_i on [t_i, t_i+1), theta_0 before t_0),
its window integral summed here piece by piece; and the counts and indices out of range
refused with fmi2Error / fmi3Error and one message."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract

from helpers.controller_host import ERROR, VR, assert_refused_in_one_message, make_controller, status_of
from helpers.controller_host3 import Host3
from helpers.paths import CONTROLLER_FMU3_PATH

STEP, DURATION, KI, KP = 0.05, 40.0, 0.003, 0.12
PERIOD = 2.0 * math.pi
SCHEDULE = [(0.0, 0.0), (5.0, 0.5), (9.0, -0.3), (20.0, 1.2), (21.0, 1.0), (33.3, -2.0)]
N = len(SCHEDULE)
TIMES = [t for t, _ in SCHEDULE] + [100.0 + i for i in range(16 - N)]   # unused beyond N
HEADINGS = [h for _, h in SCHEDULE] + [7.0] * (16 - N)
FMI2_VR = {f"schedule_time[{i + 1}]": 100 + i for i in range(16)}
FMI2_VR.update({f"schedule_heading[{i + 1}]": 200 + i for i in range(16)})
SCHEDULE_VR3 = {"schedule_time": 40, "schedule_heading": 41}


def reference(t: float) -> float:
    value = SCHEDULE[0][1]
    for t_i, h_i in SCHEDULE:
        if t >= t_i:
            value = h_i
    return value


def reference_integral(a: float, b: float) -> float:
    """int_a^b theta_r, piece by piece (theta_0 before t_0)."""
    edges = [-math.inf] + [t for t, _ in SCHEDULE[1:]] + [math.inf]
    values = [SCHEDULE[0][1]] + [h for _, h in SCHEDULE[1:]]
    pieces = [v * max(0.0, min(b, hi) - max(a, lo)) for lo, hi, v in zip(edges, edges[1:], values)]
    return math.fsum(pieces)


def _grid() -> np.ndarray:
    base = np.arange(0.0, DURATION + 0.5 * STEP, STEP)
    kinks = [t for t, _ in SCHEDULE[1:]] + [t + PERIOD for t, _ in SCHEDULE[1:]]
    keep = [t for t in base if min(abs(k - t) for k in kinks) > 1e-3 * STEP]
    return np.unique(np.concatenate([keep, [k for k in kinks if k < DURATION]]))


def _fmi2(law: int):
    host = make_controller(initialize=False, stop_time=DURATION)
    host.fmu.setupExperiment(startTime=0.0, stopTime=DURATION)
    host.fmu.enterInitializationMode()
    host.set(law=law, ki=KI, kp=KP, communication_step=STEP)
    host.fmu.setInteger([VR["schedule_count"]], [N])
    host.fmu.setReal([FMI2_VR[f"schedule_time[{i + 1}]"] for i in range(16)], TIMES)
    host.fmu.setReal([FMI2_VR[f"schedule_heading[{i + 1}]"] for i in range(16)], HEADINGS)
    host.fmu.exitInitializationMode()
    return host


@pytest.mark.parametrize("law", [1, 2])
def test_fmi2_schedule_is_the_definition(law):
    """theta = omega = 0: law 1 gives T_I = K_I int_{t-T}^{t} theta_r, law 2 kp theta_r."""
    host = _fmi2(law)
    grid = _grid()
    try:
        for t, t_next in zip(grid, grid[1:]):
            heading, theta_r = host.get("heading_torque", "theta_reference")
            assert theta_r == reference(t), t
            expected = KI * reference_integral(t - PERIOD, t) if law == 1 else KP * theta_r
            assert heading == pytest.approx(expected, rel=1e-12, abs=1e-15), t
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
    finally:
        host.free()


def test_fmi3_schedule_arrays(tmp_path):
    host = Host3(extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path)), initialize=False)
    fmu = host.fmu
    grid = _grid()
    try:
        fmu.enterInitializationMode(startTime=0.0, stopTime=DURATION)
        fmu.setFloat64([VR["ki"], VR["communication_step"]], [KI, STEP])
        fmu.setInt32([VR["schedule_count"]], [N])
        fmu.setFloat64([SCHEDULE_VR3["schedule_time"], SCHEDULE_VR3["schedule_heading"]],
                       TIMES + HEADINGS)
        assert list(fmu.getFloat64([SCHEDULE_VR3["schedule_heading"]], nValues=16)) == HEADINGS
        fmu.exitInitializationMode()
        for t, t_next in zip(grid, grid[1:]):
            heading, theta_r = fmu.getFloat64([VR["heading_torque"], VR["theta_reference"]])
            assert theta_r == reference(t), t
            assert heading == pytest.approx(KI * reference_integral(t - PERIOD, t), rel=1e-12,
                                            abs=1e-15), t
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        # An array set with the wrong number of values, and an element's FMI 2.0 reference.
        fmu2 = host
        fmu2.expect("fmi3GetFloat64 an array with too few values",
                    lambda: fmu.getFloat64([SCHEDULE_VR3["schedule_time"]], nValues=15),
                    "nValues = 15", "hold 16")
        fmu2.expect("fmi3GetFloat64 an FMI 2.0 element reference",
                    lambda: fmu.getFloat64([100]), "no Float64 variable", "100")
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_fmi3_a_failed_set_changes_nothing(tmp_path):
    host = Host3(extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path)), initialize=False)
    fmu = host.fmu
    try:
        fmu.enterInitializationMode(startTime=0.0)
        before = list(fmu.getFloat64([SCHEDULE_VR3["schedule_time"]], nValues=16))
        host.expect("fmi3SetFloat64 an array then a bad ki",
                    lambda: fmu.setFloat64([SCHEDULE_VR3["schedule_time"], VR["ki"]],
                                           [5.0 + i for i in range(16)] + [-1.0]), "ki must be")
        assert list(fmu.getFloat64([SCHEDULE_VR3["schedule_time"]], nValues=16)) == before
    finally:
        fmu.freeInstance()


@pytest.mark.parametrize("case, call, words", [
    ("schedule_count 17", lambda f: f.setInteger([VR["schedule_count"]], [17]),
     ("schedule_count must be an integer 0 .. 16", "got 17")),
    ("schedule_count -1", lambda f: f.setInteger([VR["schedule_count"]], [-1]),
     ("schedule_count must be an integer 0 .. 16",)),
    ("schedule_time[17]", lambda f: f.setReal([116], [1.0]), ("no Real variable", "116")),
    ("schedule_heading[0]", lambda f: f.getReal([199]), ("no Real variable", "199")),
], ids=lambda v: v if isinstance(v, str) else "")
def test_fmi2_bad_counts_and_indices_are_refused(case, call, words):
    assert_refused_in_one_message(call, words)


@pytest.mark.parametrize("times, heading, words", [
    ([0.0, 5.0, 5.0], 0.0, "schedule_time must increase strictly"),
    ([0.0, 5.0, 3.0], 0.0, "schedule_time must increase strictly"),
    ([0.0, math.nan, 9.0], 0.0, "schedule_time must be finite"),
    ([0.0, 5.0, 9.0], math.inf, "schedule_heading must be finite"),
])
def test_a_bad_schedule_is_refused_at_initialization(times, heading, words):
    """Within schedule_count; the same values beyond it are not used, so not checked."""
    for count, refused in ((3, True), (1, False)):
        host = make_controller(initialize=False)
        try:
            host.fmu.setupExperiment(startTime=0.0)
            host.fmu.enterInitializationMode()
            host.fmu.setInteger([VR["schedule_count"]], [count])
            host.fmu.setReal([100, 101, 102], times)
            host.fmu.setReal([202], [heading])
            host.log.clear()
            status = status_of(host.fmu.exitInitializationMode)
            assert (status == ERROR) == refused, (times, heading, count)
            if refused:
                assert words in host.log[0].message
        finally:
            host.free()
