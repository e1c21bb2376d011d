"""The FMI 3.0 controller (dist/SleighController-fmi3.fmu) against the FMI 2.0 one (itself
checked against the harness's controllers in test_controller.py): the same core, so the
same outputs and output derivatives bit for bit; the same state discipline; bad input gets
fmi3Error and one message ("ROBUSTNESS | SleighController fmi3..." rows)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract

from harness.simulation.grid import communication_grid
from helpers.controller_host import OUTPUTS, VR, heading_signal, make_controller
from helpers.controller_host3 import Host3
from helpers.paths import CONTROLLER_FMU3_PATH

TURN = {"forcing_amplitude": -1.1403, "ki": 0.003}
ERROR = 3


@pytest.fixture(scope="module")
def unzipped3(tmp_path_factory):
    return extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path_factory.mktemp("ctrl3")))


def test_fmi3_equals_fmi2_bit_for_bit(unzipped3):
    grid = communication_grid(200.0, 0.05, breakpoints=(150.0, 150.0 + 2 * math.pi))
    two = make_controller(TURN, stop_time=200.0)
    three = Host3(unzipped3, TURN, stop_time=200.0)
    rows2, rows3 = [], []
    try:
        for k, t in enumerate(grid):
            theta, omega = heading_signal(t)
            two.set(theta=theta, omega=omega)
            three.fmu.setFloat64([VR["theta"], VR["omega"]], [theta, omega])
            rows2.append(two.get(*OUTPUTS) + two.derivatives())
            rows3.append(list(three.fmu.getFloat64([VR[n] for n in OUTPUTS]))
                         + list(three.fmu.getOutputDerivatives([VR["tau"]] * 2, [1, 2])))
            if k + 1 < len(grid):
                h = grid[k + 1] - t
                two.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                three.fmu.doStep(t, h)
        assert three.fmu.getFloat64([1000])[0] == grid[-1] or abs(
            three.fmu.getFloat64([1000])[0] - grid[-1]) < 1e-12
        assert np.array(rows2).tobytes() == np.array(rows3).tobytes()
        state = three.fmu.getFMUState()
        blob = three.fmu.serializeFMUState(state)
        restored = three.fmu.deserializeFMUState(blob)
        three.fmu.setFMUState(restored)
        assert list(three.fmu.getFloat64([VR[n] for n in OUTPUTS])) == rows3[-1][:len(OUTPUTS)]
        three.fmu.freeFMUState(state)
        three.fmu.freeFMUState(restored)
    finally:
        two.free()
        three.fmu.freeInstance()


def test_fmi3_bad_input_is_refused(unzipped3):
    host = Host3(unzipped3, TURN)
    f = host.fmu
    try:
        host.expect("fmi3SetFloat64 theta = NaN", lambda: f.setFloat64([VR["theta"]], [math.nan]),
                    "theta", "finite")
        host.expect("fmi3SetFloat64 time (not settable)", lambda: f.setFloat64([1000], [1.0]),
                    "time")
        host.expect("fmi3SetFloat64 ki after initialization (fixed parameter)",
                    lambda: f.setFloat64([VR["ki"]], [0.1]), "fixed")
        host.expect("fmi3SetInt32 law after initialization (fixed parameter)",
                    lambda: f.setInt32([VR["law"]], [0]), "fixed")
        host.expect("fmi3GetFloat64 unknown value reference 99", lambda: f.getFloat64([99]), "99")
        host.expect("fmi3GetBoolean (no Boolean variables)", lambda: f.getBoolean([0]), "Boolean")
        host.expect("fmi3GetOutputDerivatives order 3",
                    lambda: f.getOutputDerivatives([VR["tau"]], [3]), "order")
        host.expect("fmi3DoStep h = 0", lambda: f.doStep(0.0, 0.0), "communicationStepSize")
        host.expect("fmi3DoStep currentCommunicationPoint is not the instance's time",
                    lambda: f.doStep(5.0, 0.05), "currentCommunicationPoint")
        host.expect("fmi3EnterStepMode (no event mode)", lambda: f.enterStepMode(), "event mode")
        host.expect("fmi3EnterEventMode (no event mode)", lambda: f.enterEventMode(), "event mode")
        host.expect("fmi3GetDirectionalDerivative (not provided)",
                    lambda: f.getDirectionalDerivative([VR["tau"]], [VR["theta"]], [1.0], 1),
                    "not provided")
        f.doStep(0.0, 0.05)  # still usable
    finally:
        f.freeInstance()


@pytest.mark.parametrize("name, value", [("forcing_frequency", 0.0), ("torque_limit", -1.0),
                                         ("communication_step", math.inf)])
def test_fmi3_bad_parameters_are_refused(unzipped3, name, value):
    host = Host3(unzipped3, initialize=False)
    try:
        host.fmu.enterInitializationMode(startTime=0.0)
        host.expect(f"fmi3SetFloat64 {name} = {value!r}",
                    lambda: host.fmu.setFloat64([VR[name]], [value]), name)
        host.fmu.exitInitializationMode()
    finally:
        host.fmu.freeInstance()
