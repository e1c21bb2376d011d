"""Run by tests/test_importer_findings.py in a child process (a crash must fail one
test, not kill the suite): hand an FMU instance FMU-state handles that are
not its live states, in every FMU-state function, as importers do by
mistake, and print one JSON line per call: the case, the function, the
status and the messages logged.  Last line: "usable" and the states after
ten more steps, to compare with an undisturbed instance.

    cd tests && python -m helpers.state_handle_probe 2|3 UNZIPPED_DIR GUID
"""
from __future__ import annotations

import ctypes
import json
import struct
import sys
from ctypes import byref, c_bool, c_double, c_int, c_size_t, c_void_p, create_string_buffer

import fmpy.fmi2 as f2
import fmpy.fmi3 as f3

from helpers.fmu_host import STATE_VRS, VR  # value references from the XML


def main(version: str, unzipped: str, guid: str) -> None:
    log: list[str] = []
    fmus = []

    def new():
        if version == "2":
            fmu = f2.FMU2Slave(guid=guid, unzipDirectory=unzipped, modelIdentifier="ChaplyginSleigh",
                               instanceName=f"probe{len(fmus)}")
            cb = f2.fmi2CallbackFunctions()
            cb.logger = f2.fmi2CallbackLoggerTYPE(lambda e, i, s, c, m: log.append(m.decode()))
            cb.allocateMemory = f2.fmi2CallbackAllocateMemoryTYPE(f2.calloc)
            cb.freeMemory = f2.fmi2CallbackFreeMemoryTYPE(f2.free)
            fmu._probe_callbacks = cb
            fmu.instantiate(callbacks=cb)
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.setReal([VR["forcing_amplitude"]], [2.0])
            fmu.exitInitializationMode()
        else:
            fmu = f3.FMU3Slave(guid=guid, unzipDirectory=unzipped, modelIdentifier="ChaplyginSleigh",
                               instanceName=f"probe{len(fmus)}")
            fmu.instantiate(logMessage=lambda e, s, c, m: log.append(m.decode()))
            fmu.enterInitializationMode(startTime=0.0)
            fmu.setFloat64([VR["forcing_amplitude"]], [2.0])
            fmu.exitInitializationMode()
        fmus.append(fmu)
        return fmu

    def raw(fmu, name):
        fn = getattr(ctypes.CDLL(fmu.dll._name), name)
        fn.restype = c_int
        return fn

    names = dict(zip(
        ["GetFMUstate", "SetFMUstate", "FreeFMUstate", "SerializedFMUstateSize",
         "SerializeFMUstate", "DeSerializeFMUstate"],
        ["fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
         "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"] if version == "2" else
        ["fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
         "fmi3SerializeFMUState", "fmi3DeserializeFMUState"]))

    def get_state(fmu):
        handle = c_void_p()
        assert raw(fmu, names["GetFMUstate"])(c_void_p(fmu.component), byref(handle)) == 0
        return handle

    def step(fmu, t, h=0.1):
        if version == "2":
            return raw(fmu, "fmi2DoStep")(c_void_p(fmu.component), c_double(t), c_double(h), c_int(1))
        flags = [c_bool() for _ in range(3)]
        last = c_double()
        return raw(fmu, "fmi3DoStep")(c_void_p(fmu.component), c_double(t), c_double(h), c_bool(True),
                                      *map(byref, flags), byref(last))

    def states(fmu):
        return list(fmu.getReal(STATE_VRS) if version == "2" else fmu.getFloat64(STATE_VRS))

    a, b = new(), new()
    for k in range(5):
        step(a, k * 0.1)
    blob_state = get_state(a)
    size = c_size_t()
    raw(a, names["SerializedFMUstateSize"])(c_void_p(a.component), blob_state, byref(size))
    blob = create_string_buffer(size.value)
    raw(a, names["SerializeFMUstate"])(c_void_p(a.component), blob_state, blob, c_size_t(size.value))

    live = get_state(a)                 # a live state of a
    freed = get_state(a)
    freed_value = freed.value
    raw(a, names["FreeFMUstate"])(c_void_p(a.component), byref(freed))
    others = get_state(b)               # a live state of another instance
    # foreign memory that starts with what the FMU writes first (magic)
    junk = create_string_buffer(struct.pack("<II", 0x534C4731 if version == "2" else 0x534C4733, 1) +
                                bytes(4088))

    handles = {
        "freed": c_void_p(freed_value),
        "another instance's": others,
        "foreign memory starting with the magic": c_void_p(ctypes.addressof(junk)),
    }

    def record(case, function, status):
        print(json.dumps({"case": case, "function": function, "status": status, "log": list(log)}),
              flush=True)
        log.clear()

    c = c_void_p(a.component)
    # the importer bug: the state itself where its address is expected
    log.clear()
    record("the state itself instead of its address", names["FreeFMUstate"],
           raw(a, names["FreeFMUstate"])(c, live))
    record("the state itself instead of its address", names["GetFMUstate"],
           raw(a, names["GetFMUstate"])(c, live))
    for case, handle in handles.items():
        h = c_void_p(handle.value)
        out = create_string_buffer(4096)
        record(case, names["GetFMUstate"], raw(a, names["GetFMUstate"])(c, byref(h)))
        record(case, names["SetFMUstate"], raw(a, names["SetFMUstate"])(c, h))
        record(case, names["SerializedFMUstateSize"],
               raw(a, names["SerializedFMUstateSize"])(c, h, byref(size)))
        record(case, names["SerializeFMUstate"],
               raw(a, names["SerializeFMUstate"])(c, h, out, c_size_t(4096)))
        record(case, names["DeSerializeFMUstate"],
               raw(a, names["DeSerializeFMUstate"])(c, blob, c_size_t(len(blob)), byref(h)))
        record(case, names["FreeFMUstate"], raw(a, names["FreeFMUstate"])(c, byref(h)))
        assert h.value == handle.value, case  # never written
    assert junk.raw[8:4096] == bytes(4088)
    # a's live state still works, and so does a
    assert raw(a, names["SetFMUstate"])(c, live) == 0
    assert raw(a, names["FreeFMUstate"])(c, byref(live)) == 0 and live.value is None
    assert raw(b, names["FreeFMUstate"])(c_void_p(b.component), byref(others)) == 0
    raw(a, names["FreeFMUstate"])(c, byref(blob_state))
    for k in range(5, 15):
        assert step(a, k * 0.1) == 0
    print(json.dumps({"usable": states(a)}), flush=True)
    for fmu in fmus:
        fmu.terminate()
        fmu.freeInstance()


if __name__ == "__main__":
    main(*sys.argv[1:4])
