"""FMU state: get/set, serialise/deserialise (also into a fresh instance),
bit-identical continuation, and the refusal of corrupted, truncated, extended,
foreign and wrong-type states (fmi2Error with a logged message, the instance
still usable afterwards)."""
from __future__ import annotations

import struct
from ctypes import addressof, byref, c_size_t, create_string_buffer

import numpy as np
import pytest
from fmpy.fmi2 import fmi2FMUstate

from helpers.state_format import FIELDS, N_DOUBLES, fnv1a, sealed
from helpers.fmu_host import DISCARD, ERROR, OK, STATE_VRS, STATES, VR, make_host, status_of

# tau, states, derivatives, kinetic_energy, constraint_force; the parameters
OUTPUT_VRS = [v for k, v in VR.items() if k in ("tau", "kinetic_energy", "constraint_force") or
              k in STATES or k.startswith("der(")]
PARAM_VRS = [VR[k] for k in ("m", "I", "I_r", "b", "c", "forcing_amplitude", "forcing_frequency",
                             "forcing_phase", "rel_tol", "abs_tol")]
START = {"forcing_amplitude": 2.0, "c": 0.7}
H = 0.1

# The serialised layout documented in fmu/src/plant/sleigh_instance.h (format version 2).
HEADER = struct.Struct("<4sIIII")


def reseal(data: bytes) -> bytes:
    """Recompute the checksum after a deliberate edit."""
    return sealed(data)


def edit_double(data: bytes, name: str, value: float) -> bytes:
    offset = HEADER.size + 8 * FIELDS.index(name)
    return reseal(data[:offset] + struct.pack("<d", value) + data[offset + 8:])


def drive(host, t, n):
    """n co-simulation steps from t with an external torque given as a
    quadratic (value, rate and acceleration); all outputs after each step."""
    out = []
    for _ in range(n):
        host.fmu.setReal([VR["tau"]], [0.3 * np.sin(2 * t)])
        host.fmu.setRealInputDerivatives([VR["tau"]] * 2, [1, 2],
                                         [0.6 * np.cos(2 * t), -1.2 * np.sin(2 * t)])
        host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        t = round(t + H, 10)
        out.append(host.fmu.getReal(OUTPUT_VRS))
    return t, np.array(out)


def bits(a) -> bytes:
    return np.asarray(a, dtype=np.float64).tobytes()


def mid_polynomial(host, t):
    """Leave an input polynomial set but not yet stepped over: the state must
    carry tau, its derivatives and their expansion point too."""
    host.fmu.setReal([VR["tau"]], [0.25])
    host.fmu.setRealInputDerivatives([VR["tau"]] * 2, [1, 2], [-0.5, 0.125])
    host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H / 2)
    return round(t + H / 2, 10)


@pytest.fixture
def cs(unzipped, model_description):
    hosts = []

    def factory(start=START, kind="CS", initialize=True):
        h = make_host(unzipped, model_description, kind, start=start, initialize=initialize)
        hosts.append(h)
        return h
    yield factory
    for h in hosts:
        h.free()


def test_save_run_restore_run_is_bit_identical(cs):
    host, undisturbed = cs(), cs()
    t, _ = drive(host, 0.0, 30)
    drive(undisturbed, 0.0, 30)
    t = mid_polynomial(host, t)
    mid_polynomial(undisturbed, 3.0)
    state = host.fmu.getFMUstate()
    _, first = drive(host, t, 25)
    host.fmu.setFMUstate(state)
    _, second = drive(host, t, 25)
    _, reference = drive(undisturbed, t, 25)
    assert bits(first) == bits(second) == bits(reference)
    # restoring twice works too (the state is not consumed)
    host.fmu.setFMUstate(state)
    assert bits(drive(host, t, 25)[1]) == bits(first)
    host.fmu.freeFMUstate(state)
    assert state.value is None
    assert host.errors() == []


def test_state_moves_to_another_instance_of_the_same_type_by_serialisation(cs):
    """An FMU state belongs to the instance that made it (issue 11, item 1:
    another instance's handle is refused); the way to move it is its
    serialisation, which carries parameters, time and input bit for bit."""
    source = cs()
    target = cs(start={"m": 3.0, "forcing_amplitude": 0.0})  # other parameters, other time
    drive(target, 0.0, 3)
    t, _ = drive(source, 0.0, 20)
    state = source.fmu.getFMUstate()
    target.clear_log()
    assert status_of(lambda: target.fmu.setFMUstate(state)) == ERROR
    [record] = target.log
    assert "not a state of this FMU instance" in record.message
    moved = target.fmu.deSerializeFMUstate(source.fmu.serializeFMUstate(state))
    target.fmu.setFMUstate(moved)
    assert bits(target.fmu.getReal(PARAM_VRS)) == bits(source.fmu.getReal(PARAM_VRS))
    assert bits(drive(target, t, 20)[1]) == bits(drive(source, t, 20)[1])
    source.fmu.freeFMUstate(state)
    target.fmu.freeFMUstate(moved)


def test_serialized_state_continues_bit_identically_in_a_fresh_instance(cs):
    host = cs()
    t, _ = drive(host, 0.0, 30)
    t = mid_polynomial(host, t)
    state = host.fmu.getFMUstate()
    blob = host.fmu.serializeFMUstate(state)
    size = c_size_t()
    host.fmu.fmi2SerializedFMUstateSize(host.c, state, byref(size))
    assert size.value == len(blob) == HEADER.size + 8 * N_DOUBLES + 8

    # the bytes hold what the instance reports
    magic, version, total, fmu_type, phase = HEADER.unpack_from(blob)
    assert (magic, version, total, fmu_type) == (b"CSLG", 2, len(blob), 1)
    values = dict(zip(FIELDS, struct.unpack_from(f"<{N_DOUBLES}d", blob, HEADER.size)))
    assert values["time"] == t
    assert [values[n] for n in ("u", "omega", "theta", "x", "y", "phi", "phi_dot")] == \
        host.fmu.getReal(STATE_VRS)
    assert values["tau"] == 0.25 and values["tau_rate"] == -0.5 and values["tau_accel"] == 0.125
    assert values["c"] == 0.7 and values["forcing_amplitude"] == 2.0
    assert struct.unpack_from("<Q", blob, len(blob) - 8)[0] == fnv1a(blob[:-8])

    fresh = cs(initialize=False)  # instantiated only, default parameters
    restored = fresh.fmu.deSerializeFMUstate(blob)
    fresh.fmu.setFMUstate(restored)
    assert fresh.fmu.serializeFMUstate(restored) == blob
    assert bits(fresh.fmu.getReal(OUTPUT_VRS + PARAM_VRS)) == bits(host.fmu.getReal(OUTPUT_VRS + PARAM_VRS))
    assert bits(drive(fresh, t, 40)[1]) == bits(drive(host, t, 40)[1])
    fresh.fmu.freeFMUstate(restored)
    host.fmu.freeFMUstate(state)
    assert host.errors() == [] and fresh.errors() == []


def _me_in_continuous_time(host, t, x, tau):
    host.fmu.enterEventMode()
    host.fmu.newDiscreteStates()
    host.fmu.enterContinuousTimeMode()
    host.fmu.setTime(t)
    host.fmu.setContinuousStates(np.ctypeslib.as_ctypes(np.array(x, float)), 7)
    host.fmu.setReal([VR["tau"]], [tau])


def test_model_exchange_state_round_trip(cs):
    me = cs(kind="ME")
    _me_in_continuous_time(me, 1.5, [0.3, -0.7, 0.4, 1.0, 2.0, 0.1, 0.9], 0.25)
    before = me.fmu.getReal(OUTPUT_VRS)
    state = me.fmu.getFMUstate()
    blob = me.fmu.serializeFMUstate(state)
    me.fmu.setTime(9.0)
    me.fmu.setContinuousStates(np.ctypeslib.as_ctypes(np.ones(7)), 7)
    me.fmu.setReal([VR["tau"]], [-4.0])
    assert me.fmu.getReal(OUTPUT_VRS) != before
    me.fmu.setFMUstate(state)
    assert bits(me.fmu.getReal(OUTPUT_VRS)) == bits(before)

    fresh = cs(kind="ME", initialize=False)
    restored = fresh.fmu.deSerializeFMUstate(blob)
    fresh.fmu.setFMUstate(restored)
    assert bits(fresh.fmu.getReal(OUTPUT_VRS)) == bits(before)
    # it is in continuous-time mode, as saved: states can be set right away
    fresh.fmu.setContinuousStates(np.ctypeslib.as_ctypes(np.zeros(7)), 7)
    me.fmu.freeFMUstate(state)
    fresh.fmu.freeFMUstate(restored)
    assert me.errors() == [] and fresh.errors() == []


def _refused(host, blob, *words):
    """Deserialising blob fails with fmi2Error, one logged error naming the
    problem, and leaves the caller's state pointer alone."""
    host.clear_log()
    state = fmi2FMUstate()
    buffer = create_string_buffer(blob, size=len(blob))
    status = status_of(lambda: host.fmu.fmi2DeSerializeFMUstate(host.c, buffer, len(blob),
                                                                byref(state)))
    assert status == ERROR
    assert state.value is None
    [record] = host.log
    assert record.status == ERROR and record.category == "logStatusError"
    assert "fmi2DeSerializeFMUstate" in record.message
    for w in words:
        assert w in record.message, (w, record.message)
    return record.message


def _still_usable(host, blob, t, expected):
    state = host.fmu.deSerializeFMUstate(blob)
    host.fmu.setFMUstate(state)
    host.fmu.freeFMUstate(state)
    assert bits(drive(host, t, 10)[1]) == bits(expected)


def test_every_flipped_byte_is_refused(cs):
    host = cs()
    t, _ = drive(host, 0.0, 10)
    state = host.fmu.getFMUstate()
    blob = host.fmu.serializeFMUstate(state)
    host.fmu.freeFMUstate(state)
    expected = drive(cs(), 0.0, 20)[1][10:]
    messages = set()
    for position in range(len(blob)):
        for mask in (0x01, 0x80, 0xFF):
            bad = bytearray(blob)
            bad[position] ^= mask
            if position < 4:
                words = ["not a serialized state"]
            elif position < 8:
                words = ["format version"]
            elif position < 12:
                words = ["size field"]
            else:
                words = ["checksum mismatch"]
            messages.add(_refused(host, bytes(bad), *words))
    print(sorted(messages)[:6])
    _still_usable(host, blob, t, expected)


@pytest.mark.parametrize("change", [-1, -8, -(HEADER.size + 8 * N_DOUBLES + 7), +1, +8, "doubled"])
def test_truncated_or_extended_state_is_refused(cs, change):
    host = cs()
    t, _ = drive(host, 0.0, 10)
    state = host.fmu.getFMUstate()
    blob = host.fmu.serializeFMUstate(state)
    host.fmu.freeFMUstate(state)
    if change == "doubled":
        bad = blob + blob
    elif change < 0:
        bad = blob[:change]
    else:
        bad = blob + b"\0" * change
    _refused(host, bad, f"{len(bad)} bytes", f"has {len(blob)}")
    _still_usable(host, blob, t, drive(cs(), 0.0, 20)[1][10:])


@pytest.mark.parametrize("edit, words", [
    (lambda b: edit_double(b, "u", float("nan")), ["field 1 is not finite"]),
    (lambda b: edit_double(b, "time", float("inf")), ["field 0 is not finite"]),
    (lambda b: edit_double(b, "m", -1.0), ["invalid parameter", "m must"]),
    (lambda b: edit_double(b, "rel_tol", 0.0), ["invalid parameter", "rel_tol must"]),
    (lambda b: reseal(b[:16] + struct.pack("<I", 3) + b[20:]), ["invalid phase 3"]),
    (lambda b: reseal(b[:16] + struct.pack("<I", 0) + b[20:]), ["invalid phase 0"]),
    (lambda b: reseal(b[:16] + struct.pack("<I", 1 << 9) + b[20:]), ["invalid phase 512"]),
    (lambda b: reseal(b[:12] + struct.pack("<I", 0) + b[16:]),
     ["a model-exchange state given to a co-simulation instance"]),
    (lambda b: reseal(b[:4] + struct.pack("<I", 1) + b[8:]), ["format version 1"]),
])
def test_well_sealed_but_invalid_content_is_refused(cs, edit, words):
    """Edits with a correct checksum: the content itself is validated."""
    host = cs()
    t, _ = drive(host, 0.0, 10)
    state = host.fmu.getFMUstate()
    blob = host.fmu.serializeFMUstate(state)
    host.fmu.freeFMUstate(state)
    _refused(host, edit(blob), *words)
    _still_usable(host, blob, t, drive(cs(), 0.0, 20)[1][10:])


def test_model_exchange_state_is_refused_by_a_cs_instance(cs):
    me, co = cs(kind="ME"), cs()
    _me_in_continuous_time(me, 0.0, np.zeros(7), 0.0)
    me_state = me.fmu.getFMUstate()
    me_blob = me.fmu.serializeFMUstate(me_state)
    t, _ = drive(co, 0.0, 5)
    co.clear_log()
    assert status_of(lambda: co.fmu.setFMUstate(me_state)) == ERROR
    [record] = co.log
    assert record.category == "logStatusError"
    assert "not a state of this FMU instance" in record.message
    _refused(co, me_blob, "a model-exchange state given to a co-simulation instance")
    # and the other way round
    co_state = co.fmu.getFMUstate()
    me.clear_log()
    assert status_of(lambda: me.fmu.setFMUstate(co_state)) == ERROR
    assert "not a state of this FMU instance" in me.log[0].message
    _refused(me, co.fmu.serializeFMUstate(co_state), "a co-simulation state given to a model-exchange instance")
    # both carry on undisturbed
    assert bits(drive(co, t, 10)[1]) == bits(drive(cs(), 0.0, 15)[1][5:])
    me.fmu.setContinuousStates(np.ctypeslib.as_ctypes(np.ones(7)), 7)
    me.fmu.freeFMUstate(me_state)
    co.fmu.freeFMUstate(co_state)


def test_get_state_reuses_an_existing_state(cs):
    host = cs()
    state = fmi2FMUstate()
    host.fmu.fmi2GetFMUstate(host.c, byref(state))
    pointer = state.value
    t, _ = drive(host, 0.0, 10)
    at_t = host.fmu.getReal(OUTPUT_VRS)
    host.fmu.fmi2GetFMUstate(host.c, byref(state))          # overwrite in place
    assert state.value == pointer
    drive(host, t, 5)
    host.fmu.setFMUstate(state)
    assert bits(host.fmu.getReal(OUTPUT_VRS)) == bits(at_t)  # the later state, not the first
    # deserialising into an existing state reuses it as well
    blob = host.fmu.serializeFMUstate(state)
    drive(host, t, 3)
    other = host.fmu.getFMUstate()
    again = host.fmu.deSerializeFMUstate(blob, state=other)
    assert again.value == other.value
    host.fmu.setFMUstate(other)
    assert bits(host.fmu.getReal(OUTPUT_VRS)) == bits(at_t)
    for s in (state, other):
        host.fmu.freeFMUstate(s)
        assert s.value is None
    host.fmu.freeFMUstate(state)  # freeing NULL is a no-op
    assert host.errors() == []


def test_foreign_pointer_is_refused_and_not_written(cs):
    """A pointer that is not one of this FMU's states (here zeroed memory)."""
    host = cs()
    t, _ = drive(host, 0.0, 5)
    junk = create_string_buffer(4096)
    foreign = fmi2FMUstate(addressof(junk))
    size = c_size_t()
    out = create_string_buffer(4096)
    state = host.fmu.getFMUstate()
    blob = host.fmu.serializeFMUstate(state)
    host.fmu.freeFMUstate(state)
    calls = {
        "fmi2GetFMUstate": lambda: host.fmu.fmi2GetFMUstate(host.c, byref(foreign)),
        "fmi2SetFMUstate": lambda: host.fmu.fmi2SetFMUstate(host.c, foreign),
        "fmi2FreeFMUstate": lambda: host.fmu.fmi2FreeFMUstate(host.c, byref(foreign)),
        "fmi2SerializedFMUstateSize": lambda: host.fmu.fmi2SerializedFMUstateSize(host.c, foreign,
                                                                                 byref(size)),
        "fmi2SerializeFMUstate": lambda: host.fmu.fmi2SerializeFMUstate(host.c, foreign, out, 4096),
        "fmi2DeSerializeFMUstate": lambda: host.fmu.fmi2DeSerializeFMUstate(
            host.c, create_string_buffer(blob, len(blob)), len(blob), byref(foreign)),
    }
    for name, call in calls.items():
        host.clear_log()
        assert status_of(call) == ERROR, name
        [record] = host.log
        assert record.message.startswith(name) and "not a state of this FMU" in record.message
        assert junk.raw == bytes(4096), name
    assert bits(drive(host, t, 10)[1]) == bits(drive(cs(), 0.0, 15)[1][5:])


def test_serialize_into_a_short_buffer_is_refused(cs):
    host = cs()
    state = host.fmu.getFMUstate()
    size = c_size_t()
    host.fmu.fmi2SerializedFMUstateSize(host.c, state, byref(size))
    buffer = create_string_buffer(size.value)
    host.clear_log()
    assert status_of(lambda: host.fmu.fmi2SerializeFMUstate(host.c, state, buffer,
                                                            size.value - 1)) == ERROR
    assert f"buffer of {size.value - 1} bytes, {size.value} needed" in host.log[0].message
    assert buffer.raw == bytes(size.value)
    host.fmu.freeFMUstate(state)


def test_state_saved_before_a_discarded_step_rescues_the_instance(cs):
    """After fmi2Discard the instance can go back to a saved state and carry on."""
    host = cs(start={"forcing_amplitude": 1e308, "b": 0.0})
    state = host.fmu.getFMUstate()
    assert status_of(lambda: host.fmu.doStep(currentCommunicationPoint=0.0,
                                             communicationStepSize=1.0)) == DISCARD
    host.fmu.setFMUstate(state)
    assert host.fmu.getStatus(0) == OK  # fmi2DoStepStatus
    host.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    host.fmu.freeFMUstate(state)
