"""The controller's serialised FMU state carries a checksum (format version 2,
the plant's sleigh_checksum in its last 8 bytes): 20 000 random single-byte
and single-bit changes of a real serialised state, FMI 2.0 and 3.0, are every
one refused with Error and one message; the instance stays usable (the true
state deserialises afterwards and the run goes on as before).  Before,
10 414 of 20 000 mutated states were accepted."""
from __future__ import annotations

import random
from ctypes import byref, c_char, c_int, c_size_t, c_ubyte, c_void_p

import pytest
from fmpy import extract

from helpers.controller_host import OUTPUTS, VR, heading_signal, make_controller
from helpers.controller_host3 import Host3
from helpers.paths import CONTROLLER_FMU3_PATH
from helpers.state_format import fnv1a

TURN = {"forcing_amplitude": -1.1403, "ki": 0.003}
ERROR = 3
MUTATIONS = 20_000


@pytest.fixture(scope="module")
def unzipped3(tmp_path_factory):
    return extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path_factory.mktemp("ctrl3")))


def _steps(step, set_inputs, t0: float, n: int) -> float:
    t = t0
    for _ in range(n):
        set_inputs(*heading_signal(t))
        step(t, 0.05)
        t += 0.05
    return t


@pytest.mark.parametrize("version", ["2", "3"])
def test_every_mutated_state_is_refused(version, unzipped3):
    if version == "2":
        host = make_controller(TURN)
        fmu, log = host.fmu, host.log
        set_inputs = lambda theta, omega: host.set(theta=theta, omega=omega)  # noqa: E731
        step = lambda t, h: fmu.doStep(t, h)  # noqa: E731
        outputs = lambda: list(fmu.getReal([VR[n] for n in OUTPUTS]))  # noqa: E731
        name = "fmi2DeSerializeFMUstate"
        serialize, set_state = fmu.serializeFMUstate, fmu.setFMUstate
    else:
        host = Host3(unzipped3, TURN)
        fmu, log = host.fmu, host.log
        set_inputs = lambda theta, omega: fmu.setFloat64([VR["theta"], VR["omega"]], [theta, omega])  # noqa: E731
        step = lambda t, h: fmu.doStep(t, h)  # noqa: E731
        outputs = lambda: list(fmu.getFloat64([VR[n] for n in OUTPUTS]))  # noqa: E731
        name = "fmi3DeserializeFMUState"
        serialize, set_state = fmu.serializeFMUState, fmu.setFMUState
    raw = getattr(fmu.dll, name)
    raw.restype = c_int
    component = c_void_p(fmu.component)
    try:
        t = _steps(step, set_inputs, 0.0, 200)  # a window of stored samples
        state = fmu.getFMUstate() if version == "2" else fmu.getFMUState()
        blob = bytes(serialize(state))
        assert int.from_bytes(blob[-8:], "little") == fnv1a(blob[:-8])
        expected = outputs()
        t_expected = _steps(step, set_inputs, t, 20)
        expected_after = outputs()
        rng = random.Random(18)
        accepted, messages = [], set()
        byte = c_char if version == "2" else c_ubyte  # fmpy's argtypes
        for k in range(MUTATIONS):
            bad = bytearray(blob)
            at = rng.randrange(len(bad))
            bad[at] ^= (1 << rng.randrange(8)) if k % 2 else rng.randrange(1, 256)
            buffer = (byte * len(bad)).from_buffer(bad)
            log.clear()
            handle = c_void_p()
            status = raw(component, buffer, c_size_t(len(bad)), byref(handle))
            if status != ERROR or handle.value is not None:
                accepted.append((at, status))
            assert len(log) == 1, (at, log)
            first = log[0]
            logged = (first.status, first.message) if version == "2" else (first[0], first[2])
            assert logged[0] == ERROR, (at, log)
            messages.add(logged[1])
        assert accepted == []
        message = next(m for m in messages if "checksum" in m)
        assert f"{name}: checksum mismatch (corrupted state)" in message
        print(f"ROBUSTNESS | SleighController {name} a state with one byte changed | {ERROR} | "
              f"logStatusError | {message}")
        # Still usable: the true state deserialises and the run goes on as it did.
        restored = (fmu.deSerializeFMUstate(blob) if version == "2"
                    else fmu.deserializeFMUState(blob))
        set_state(restored)
        assert outputs() == expected
        assert _steps(step, set_inputs, t, 20) == t_expected
        assert outputs() == expected_after
    finally:
        host.free() if version == "2" else fmu.freeInstance()
