"""The controller FMU on the plant's generic host layer (fmu/src/common/sleigh_host.c): FMU states
are checked by address in the instance's registry and deserialised in place as the plant's
are, and log categories are switched one by one."""
from __future__ import annotations

from ctypes import byref, c_char, c_void_p

from fmpy.fmi2 import fmi2FMUstate

from helpers.controller_host import (ERROR, OK, OUTPUTS, heading_signal, make_controller,
                                     status_of)

TURN = {"forcing_amplitude": -1.1403, "ki": 0.003}
H = 0.05


def steps(host, t0: float, n: int) -> tuple[list[list[float]], float]:
    """n communication steps from t0 along the heading signal: the outputs before each."""
    rows = []
    for t in (t0 + k * H for k in range(n)):
        host.set(**dict(zip(("theta", "omega"), heading_signal(t))))
        rows.append(host.get(*OUTPUTS) + host.derivatives())
        host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
    return rows, t0 + n * H


def deserialize_into(f, blob: bytes, state) -> int:
    return f.fmi2DeSerializeFMUstate(f.component, (c_char * len(blob)).from_buffer_copy(blob),
                                     len(blob), byref(state))


def test_deserialising_into_a_live_state_overwrites_it_in_place():
    host = make_controller(TURN)
    try:
        f = host.fmu
        _, t = steps(host, 0.0, 30)
        early = f.getFMUstate()
        blob = bytes(f.serializeFMUstate(early))
        later_rows, t_later = steps(host, t, 30)
        kept = fmi2FMUstate(f.getFMUstate().value)  # a second live state, at t_later
        handle = kept.value
        assert status_of(lambda: deserialize_into(f, blob, kept)) == OK
        assert kept.value == handle  # the same state, its content replaced
        f.setFMUstate(kept)
        assert steps(host, t, 30)[0] == later_rows  # back at t: the same 30 steps again
        f.freeFMUstate(early)
        f.freeFMUstate(kept)
        assert t_later > t
    finally:
        host.free()


def test_deserialising_into_a_foreign_handle_is_refused_and_allocates_nothing():
    host, other = make_controller(TURN), make_controller(TURN)
    try:
        steps(host, 0.0, 10)
        f = host.fmu
        state, foreign = f.getFMUstate(), other.fmu.getFMUstate()
        blob = bytes(f.serializeFMUstate(state))
        target = fmi2FMUstate(foreign.value)
        host.log.clear()
        assert status_of(lambda: deserialize_into(f, blob, target)) == ERROR
        assert target.value == foreign.value
        assert len(host.log) == 1 and "not a state of this instance" in host.log[0].message
        # a handle that is no state at all is compared, never dereferenced
        bogus = fmi2FMUstate(c_void_p(16).value)
        host.log.clear()
        assert status_of(lambda: f.setFMUstate(bogus)) == ERROR
        assert len(host.log) == 1 and "not a state of this instance" in host.log[0].message
        f.freeFMUstate(state)
        other.fmu.freeFMUstate(foreign)
    finally:
        host.free()
        other.free()


def test_log_categories_are_switched_one_by_one():
    host = make_controller(TURN)
    try:
        f = host.fmu
        host.log.clear()
        steps(host, 0.0, 1)
        assert host.log == []  # logCalls off by default (loggingOn false)
        f.setDebugLogging(True, ["logCalls"])
        steps(host, H, 1)
        assert [r.category for r in host.log] == ["logCalls"]
        assert "fmi2DoStep: sample (t = " in host.log[0].message
        host.log.clear()
        f.setDebugLogging(False, ["logStatusError"])  # errors are always logged; calls stay on
        steps(host, 2 * H, 1)
        assert [r.category for r in host.log] == ["logCalls"]
        host.log.clear()
        f.setDebugLogging(False, [])  # every category off
        steps(host, 3 * H, 1)
        assert host.log == []
        assert status_of(lambda: f.setDebugLogging(True, ["logStatistics"])) == ERROR
    finally:
        host.free()
