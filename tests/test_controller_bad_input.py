"""Bad input to the controller FMU (FMI 2.0): every refused call returns fmi2Error, logs
exactly one message in logStatusError that names the problem, and changes nothing: a run
afterwards is bit-identical to that of an undisturbed instance.

Each checked call prints "ROBUSTNESS | SleighController case | status | category |
message" (docs/robustness.md is made from these lines)."""
from __future__ import annotations

import math
import re
import struct
from ctypes import byref, c_char, c_int

import numpy as np
import pytest
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2FMUstate, free)

from helpers.controller_host import (ERROR, GUID, OUTPUTS, VR, heading_signal,
                                     make_controller, status_of, unzipped)
from helpers.paths import C_CONTROLLER
from helpers.state_format import sealed

TURN = {"forcing_amplitude": -1.1403, "ki": 0.003}
H = 0.05


def expect(host, case, call, *words):
    host.log.clear()
    got = status_of(call)
    assert got == ERROR, (case, got, host.log)
    assert len(host.log) == 1, (case, host.log)
    record = host.log[0]
    assert record.status == ERROR and record.category == "logStatusError", (case, record)
    for word in words:
        assert word in record.message, (case, word, record.message)
    print(f"ROBUSTNESS | SleighController {case} | {ERROR} | {record.category} | {record.message}")


def run(host, t0, n=40):
    """n steps of the heading signal from t0: the outputs and derivatives, as bytes."""
    out, t = [], t0
    for _ in range(n):
        theta, omega = heading_signal(t)
        host.set(theta=theta, omega=omega)
        out.append(host.get(*OUTPUTS) + host.derivatives())
        host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        t = t + H
    return np.array(out).tobytes(), t


def raw(host, name):
    return getattr(host.fmu.dll, name)


def test_bad_values_and_calls_are_refused_and_change_nothing():
    host = make_controller(TURN)
    twin = make_controller(TURN)
    try:
        first, t = run(host, 0.0)
        assert run(twin, 0.0)[0] == first
        f = host.fmu
        for name, value, words in [("theta", math.nan, ("theta", "finite")),
                                   ("omega", math.inf, ("omega", "finite"))]:
            expect(host, f"fmi2SetReal {name} = {value}", lambda: f.setReal([VR[name]], [value]),
                   *words)
        for name, value in [("forcing_amplitude", 1.0), ("ki", 0.1)]:
            expect(host, f"fmi2SetReal {name} after initialization (fixed parameter)",
                   lambda: f.setReal([VR[name]], [value]), "fixed")
        expect(host, "fmi2SetInteger law after initialization (fixed parameter)",
               lambda: f.setInteger([VR["law"]], [2]), "fixed")
        expect(host, "fmi2SetReal tau (an output)", lambda: f.setReal([VR["tau"]], [1.0]), "output")
        expect(host, "fmi2SetReal unknown value reference 99", lambda: f.setReal([99], [1.0]), "99")
        expect(host, "fmi2GetReal unknown value reference 99", lambda: f.getReal([99]), "99")
        expect(host, "fmi2GetInteger unknown value reference 0", lambda: f.getInteger([0]), "Integer")
        expect(host, "fmi2SetBoolean (no Boolean variables)", lambda: f.setBoolean([0], [True]),
               "Boolean")
        expect(host, "fmi2GetString (no String variables)", lambda: f.getString([0]), "String")
        expect(host, "fmi2GetRealOutputDerivatives of theta_mean (only tau has them)",
               lambda: f.getRealOutputDerivatives([VR["theta_mean"]], [1]), "only tau")
        expect(host, "fmi2GetRealOutputDerivatives order 3",
               lambda: f.getRealOutputDerivatives([VR["tau"]], [3]), "order")
        expect(host, "fmi2GetRealOutputDerivatives order 0",
               lambda: f.getRealOutputDerivatives([VR["tau"]], [0]), "order")
        expect(host, "fmi2SetRealInputDerivatives (canInterpolateInputs false)",
               lambda: f.setRealInputDerivatives([VR["theta"]], [1], [0.0]), "not supported")
        expect(host, "fmi2GetDirectionalDerivative (not provided)",
               lambda: f.getDirectionalDerivative([VR["tau"]], [VR["theta"]], [1.0]), "not provided")
        expect(host, "fmi2DoStep h = 0", lambda: f.doStep(t, 0.0), "communicationStepSize")
        expect(host, "fmi2DoStep h = -0.05", lambda: f.doStep(t, -H), "communicationStepSize")
        expect(host, "fmi2DoStep h = NaN", lambda: f.doStep(t, math.nan), "communicationStepSize")
        expect(host, "fmi2DoStep currentCommunicationPoint is not the instance's time",
               lambda: f.doStep(t + 1.0, H), "currentCommunicationPoint")
        expect(host, "fmi2DoStep currentCommunicationPoint = NaN",
               lambda: f.doStep(math.nan, H), "currentCommunicationPoint")
        expect(host, "fmi2SetupExperiment after initialization (wrong phase)",
               lambda: f.setupExperiment(startTime=0.0), "not allowed")
        expect(host, "fmi2ExitInitializationMode in step mode (wrong phase)",
               lambda: f.exitInitializationMode(), "not allowed")
        expect(host, "fmi2SetDebugLogging unknown category",
               lambda: f.setDebugLogging(True, ["logEverything"]), "logEverything")
        expect(host, "fmi2CancelStep (no asynchronous step)", lambda: f.cancelStep(), "cancel")
        status = c_int()
        expect(host, "fmi2GetStatus (never pending)",
               lambda: f.fmi2GetStatus(f.component, 0, byref(status)), "no status")
        # The instance goes on exactly as the undisturbed twin.
        assert run(host, t)[0] == run(twin, t)[0]
    finally:
        host.free()
        twin.free()


@pytest.mark.parametrize("name, value, words", [
    ("forcing_frequency", 0.0, ("forcing_frequency", ">= 1e-6 rad/s")),
    ("forcing_frequency", -1.0, ("forcing_frequency",)),
    ("forcing_frequency", 1e-320, ("forcing_frequency", ">= 1e-6 rad/s")),
    ("forcing_amplitude", math.inf, ("forcing_amplitude", "finite")),
    ("forcing_phase", math.nan, ("forcing_phase",)),
    ("ki", -0.003, ("ki", ">= 0")),
    ("kp", math.nan, ("kp",)),
    ("kd", math.inf, ("kd",)),
    ("torque_limit", 0.0, ("torque_limit", "> 0")),
    ("torque_limit", math.nan, ("torque_limit",)),
    ("turn_time", math.nan, ("turn_time",)),
    ("heading_before", -math.inf, ("heading_before",)),
    ("heading_after", math.inf, ("heading_after",)),
    ("communication_step", -0.05, ("communication_step", ">= 0")),
])
def test_bad_parameters_are_refused(name, value, words):
    host = make_controller(initialize=False)
    try:
        host.fmu.setupExperiment(startTime=0.0)
        expect(host, f"fmi2SetReal {name} = {value!r}",
               lambda: host.fmu.setReal([VR[name]], [value]), *words)
        host.fmu.enterInitializationMode()
        host.fmu.exitInitializationMode()  # the defaults stand: the instance initialises
    finally:
        host.free()


@pytest.mark.parametrize("law", [-1, 3])
def test_bad_law_is_refused(law):
    host = make_controller(initialize=False)
    try:
        expect(host, f"fmi2SetInteger law = {law}",
               lambda: host.fmu.setInteger([VR["law"]], [law]), "law must be")
    finally:
        host.free()


def test_bad_experiments_and_phases_are_refused():
    host = make_controller(initialize=False)
    try:
        f = host.fmu
        expect(host, "fmi2SetupExperiment stopTime before startTime",
               lambda: f.setupExperiment(startTime=10.0, stopTime=5.0), "stopTime")
        expect(host, "fmi2SetupExperiment startTime = NaN",
               lambda: f.setupExperiment(startTime=math.nan), "startTime")
        expect(host, "fmi2DoStep before initialization (wrong phase)",
               lambda: f.doStep(0.0, H), "not allowed in instantiated")
        expect(host, "fmi2GetReal before initialization (wrong phase)",
               lambda: f.getReal([VR["tau"]]), "not allowed")
        expect(host, "fmi2ExitInitializationMode before entering it (wrong phase)",
               lambda: f.exitInitializationMode(), "not allowed")
    finally:
        host.free()


def _instantiate(guid: bytes, kind: int, records: list):
    fmu = FMU2Slave(guid=GUID, unzipDirectory=unzipped(), modelIdentifier="SleighController",
                    instanceName="refused")
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, message: records.append(
            (int(status), category.decode(), message.decode())))
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    component = fmu.fmi2Instantiate(b"refused", kind, guid, b"", byref(callbacks), 0, 0)
    fmu.freeLibrary()
    return component


@pytest.mark.parametrize("case, guid, kind, words", [
    ("fmi2Instantiate wrong GUID", b"{00000000-0000-0000-0000-000000000000}", 1, ("GUID",)),
    ("fmi2Instantiate fmuType ModelExchange", GUID.encode(), 0, ("co-simulation only",)),
])
def test_refused_instantiation_logs_once(case, guid, kind, words):
    records: list = []
    assert not _instantiate(guid, kind, records)
    assert len(records) == 1 and records[0][0] == ERROR, records
    for word in words:
        assert word in records[0][2]
    print(f"ROBUSTNESS | SleighController {case} | NULL | {records[0][1]} | {records[0][2]}")


def test_bad_fmu_states_are_refused():
    host = make_controller(TURN)
    other = make_controller(TURN)
    try:
        run(host, 0.0, 20)
        f = host.fmu
        foreign = other.fmu.getFMUstate()
        expect(host, "fmi2SetFMUstate another instance's state", lambda: f.setFMUstate(foreign),
               "not a state of this instance")
        expect(host, "fmi2FreeFMUstate another instance's state",
               lambda: f.freeFMUstate(foreign), "not a state of this instance")
        state = f.getFMUstate()
        blob = bytearray(f.serializeFMUstate(state))
        size = len(blob)
        buffer = (c_char * (size + 8))()
        expect(host, "fmi2SerializeFMUstate size is not the state's size",
               lambda: f.fmi2SerializeFMUstate(f.component, state, buffer, size + 8), "size")

        def deserialize(data: bytes):
            out = fmi2FMUstate()
            return f.fmi2DeSerializeFMUstate(f.component, (c_char * len(data)).from_buffer_copy(data),
                                             len(data), byref(out))

        expect(host, "fmi2DeSerializeFMUstate 10 bytes", lambda: deserialize(bytes(10)), "too few")
        bad = bytearray(blob)
        bad[0] ^= 0xFF
        expect(host, "fmi2DeSerializeFMUstate wrong magic", lambda: deserialize(bytes(bad)), "magic")
        expect(host, "fmi2DeSerializeFMUstate truncated by one sample",
               lambda: deserialize(sealed(blob[:-40] + bytes(8))), "samples")
        # The words (magic, version, phase, the integer parameters) and the doubles (time,
        # stop time, theta, omega, the real parameters) of fmu/src/controller/controller_parameters.h.
        kinds = re.findall(r"P\(arg, CVR_\w+, \d+, \"\w+\", \w+, (REAL|INTEGER),",
                           (C_CONTROLLER / "controller_parameters.h").read_text())
        words, doubles = 4 * (3 + kinds.count("INTEGER")), 8 * (4 + kinds.count("REAL"))
        assert (words, doubles) == (4 * 7, 8 * 21)
        arrays = len(re.findall(r"A\(arg, CVR_\w+,", (C_CONTROLLER /
                                                   "controller_parameters.h").read_text()))
        assert arrays == 4
        # counters, sums, x, y and the speed loop, the waypoints' 2 words and 10 doubles, the
        # array parameters (the schedule's 16 doubles each, the waypoints' 64)
        header = words + doubles + 32 + 32 + 8 * 8 + 2 * 4 + 10 * 8 + (2 * 16 + 2 * 64) * 8
        bad = bytearray(blob)
        bad[header:header + 8] = struct.pack("d", math.nan)
        expect(host, "fmi2DeSerializeFMUstate a NaN sample time",
               lambda: deserialize(sealed(bad)), "sample")
        bad = bytearray(blob)
        bad[words + doubles + 16:words + doubles + 24] = struct.pack("Q", 2**62)
        expect(host, "fmi2DeSerializeFMUstate inconsistent sample counters",
               lambda: deserialize(sealed(bad)), "counters")
        bad = bytearray(blob)
        bad[words + 5 * 8:words + 6 * 8] = struct.pack("d", -1.0)  # forcing_frequency (after 4 doubles, A)
        expect(host, "fmi2DeSerializeFMUstate an invalid parameter",
               lambda: deserialize(sealed(bad)), "forcing_frequency")
        bad = bytearray(blob)
        bad[8:12] = struct.pack("I", 64)
        expect(host, "fmi2DeSerializeFMUstate bad phase", lambda: deserialize(sealed(bad)), "phase")
        bad = bytearray(blob)
        bad[4:8] = struct.pack("I", 1)
        expect(host, "fmi2DeSerializeFMUstate format version 1 (no checksum)",
               lambda: deserialize(bytes(bad)), "format version 1")
        bad = bytearray(blob)
        bad[100] ^= 0x01
        expect(host, "fmi2DeSerializeFMUstate one bit changed", lambda: deserialize(bytes(bad)),
               "checksum mismatch")
        f.freeFMUstate(state)
        other.fmu.freeFMUstate(foreign)
    finally:
        host.free()
        other.free()
