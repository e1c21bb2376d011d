"""Run by tests/test_instance_registry.py in a child process (a crash must
fail one test, not kill the suite): hand an FMU's binary, through ctypes,
instance pointers that are not live instances -- a freed one (and free it
again), and a wild one: a buffer holding a copy of a live instance's first
bytes, so that anything read through it looks like an instance -- and print
one JSON line per call: the case, the function, the status and how many
messages were logged.  Last line: "usable", a live instance's status after
more steps.

    cd tests && python -m helpers.instance_probe UNZIPPED_DIR 2|3
"""
from __future__ import annotations

import ctypes
import json
import sys
from ctypes import (CFUNCTYPE, byref, c_bool, c_char_p, c_double, c_int, c_size_t,
                    c_uint, c_void_p, create_string_buffer)
from pathlib import Path
from xml.etree import ElementTree

LOGGED: list[str] = []

# fmi2CallbackLogger is variadic; the first five arguments are enough to record.
LOGGER2 = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p)
LOGGER3 = CFUNCTYPE(None, c_void_p, c_int, c_char_p, c_char_p)
ALLOCATE = CFUNCTYPE(c_void_p, c_size_t, c_size_t)
RELEASE = CFUNCTYPE(None, c_void_p)


class Callbacks2(ctypes.Structure):
    _fields_ = [("logger", LOGGER2), ("allocateMemory", ALLOCATE), ("freeMemory", RELEASE),
                ("stepFinished", c_void_p), ("componentEnvironment", c_void_p)]


def _log2(env, name, status, category, message):
    LOGGED.append(message.decode())


def _log3(env, status, category, message):
    LOGGED.append(message.decode())


_libc = ctypes.CDLL(None)
_libc.calloc.restype = c_void_p
_libc.calloc.argtypes = [c_size_t, c_size_t]
_libc.free.argtypes = [c_void_p]
KEEP = [LOGGER2(_log2), LOGGER3(_log3), ALLOCATE(lambda n, s: _libc.calloc(n, s)),
        RELEASE(lambda p: _libc.free(p))]


def load(unzipped: str, version: str):
    root = ElementTree.parse(Path(unzipped) / "modelDescription.xml").getroot()
    identifier = root.find("CoSimulation").get("modelIdentifier")
    token = root.get("guid" if version == "2" else "instantiationToken").encode()
    platform = "linux64" if version == "2" else "x86_64-linux"
    lib = ctypes.CDLL(str(Path(unzipped) / "binaries" / platform / f"{identifier}.so"))
    output = 2 if identifier == "SleighController" else 1  # tau / u
    return lib, token, output


class Api:
    """The few calls the probe makes, under either version's names."""

    def __init__(self, lib, version: str, token: bytes, output: int):
        self.lib, self.v, self.token, self.output = lib, version, token, output

    def fn(self, name, restype=c_int):
        f = getattr(self.lib, name)
        f.restype = restype
        return f

    def instantiate(self, name: bytes):
        if self.v == "2":
            cb = Callbacks2(KEEP[0], KEEP[2], KEEP[3], None, None)
            KEEP.append(cb)
            f = self.fn("fmi2Instantiate", c_void_p)
            return f(c_char_p(name), c_int(1), c_char_p(self.token), c_char_p(b""), byref(cb),
                     c_int(0), c_int(0))
        f = self.fn("fmi3InstantiateCoSimulation", c_void_p)
        return f(c_char_p(name), c_char_p(self.token), c_char_p(b""), c_bool(False), c_bool(False),
                 c_bool(False), c_bool(False), None, c_size_t(0), None, KEEP[1], None)

    def initialize(self, c) -> int:
        if self.v == "2":
            s = self.fn("fmi2SetupExperiment")(c_void_p(c), c_int(0), c_double(0), c_double(0),
                                               c_int(0), c_double(0))
            s |= self.fn("fmi2EnterInitializationMode")(c_void_p(c))
            return s | self.fn("fmi2ExitInitializationMode")(c_void_p(c))
        s = self.fn("fmi3EnterInitializationMode")(c_void_p(c), c_bool(False), c_double(0),
                                                  c_double(0), c_bool(False), c_double(0))
        return s | self.fn("fmi3ExitInitializationMode")(c_void_p(c))

    def calls(self):
        """(function, call(instance) -> status) for the functions probed."""
        vr = (c_uint * 1)(self.output)
        value = (c_double * 1)()
        categories = (c_char_p * 1)(b"logStatusError")
        if self.v == "2":
            return [
                ("fmi2DoStep", lambda c: self.fn("fmi2DoStep")(c, c_double(0), c_double(0.05), c_int(1))),
                ("fmi2GetReal", lambda c: self.fn("fmi2GetReal")(c, vr, c_size_t(1), value)),
                ("fmi2SetReal", lambda c: self.fn("fmi2SetReal")(c, vr, c_size_t(1), value)),
                ("fmi2SetDebugLogging",
                 lambda c: self.fn("fmi2SetDebugLogging")(c, c_int(1), c_size_t(1), categories)),
                ("fmi2GetFMUstate", lambda c: self.fn("fmi2GetFMUstate")(c, byref(c_void_p()))),
                ("fmi2Reset", lambda c: self.fn("fmi2Reset")(c)),
                ("fmi2Terminate", lambda c: self.fn("fmi2Terminate")(c)),
            ]
        flags = [c_bool() for _ in range(3)]
        last = c_double()
        return [
            ("fmi3DoStep", lambda c: self.fn("fmi3DoStep")(c, c_double(0), c_double(0.05), c_bool(True),
                                                           *map(byref, flags), byref(last))),
            ("fmi3GetFloat64", lambda c: self.fn("fmi3GetFloat64")(c, vr, c_size_t(1), value, c_size_t(1))),
            ("fmi3SetFloat64", lambda c: self.fn("fmi3SetFloat64")(c, vr, c_size_t(1), value, c_size_t(1))),
            ("fmi3SetDebugLogging",
             lambda c: self.fn("fmi3SetDebugLogging")(c, c_bool(True), c_size_t(1), categories)),
            ("fmi3GetFMUState", lambda c: self.fn("fmi3GetFMUState")(c, byref(c_void_p()))),
            ("fmi3Reset", lambda c: self.fn("fmi3Reset")(c)),
            ("fmi3Terminate", lambda c: self.fn("fmi3Terminate")(c)),
        ]

    def free(self, c) -> None:
        f = self.fn("fmi2FreeInstance" if self.v == "2" else "fmi3FreeInstance", None)
        f(c_void_p(c))


def record(case: str, function: str, status) -> None:
    print(json.dumps({"case": case, "function": function, "status": status,
                      "messages": list(LOGGED)}), flush=True)
    LOGGED.clear()


def main(unzipped: str, version: str) -> None:
    lib, token, output = load(unzipped, version)
    api = Api(lib, version, token, output)
    free_name = "fmi2FreeInstance" if version == "2" else "fmi3FreeInstance"
    live, doomed = api.instantiate(b"live"), api.instantiate(b"doomed")
    assert live and doomed and api.initialize(live) == 0 and api.initialize(doomed) == 0
    # Wild: the first 512 bytes of a live instance (its dialect, logger and
    # phase pointers, as a magic number would be) in memory the FMU never made.
    # No more than the instance's allocation holds (AddressSanitizer, under ./build.sh
    # sanitize, stops a read past it).
    usable = ctypes.CDLL(None).malloc_usable_size
    usable.restype, usable.argtypes = ctypes.c_size_t, [c_void_p]
    wild = create_string_buffer(ctypes.string_at(live, min(512, usable(live))), 4096)
    wild_before = wild.raw
    LOGGED.clear()

    api.free(doomed)
    record("freed", free_name, None)
    for function, call in api.calls():
        record("freed", function, call(c_void_p(doomed)))
    api.free(doomed)  # the second free
    record("freed twice", free_name, None)
    for function, call in api.calls():
        record("wild", function, call(c_void_p(ctypes.addressof(wild))))
    api.free(ctypes.addressof(wild))
    record("wild", free_name, None)
    assert wild.raw == wild_before, "the FMU wrote through a wild pointer"

    # The live instance is untouched and still steps.
    statuses = []
    for k in range(3):
        if version == "2":
            statuses.append(api.fn("fmi2DoStep")(c_void_p(live), c_double(0.05 * k), c_double(0.05),
                                                 c_int(1)))
        else:
            flags = [c_bool() for _ in range(3)]
            last = c_double()
            statuses.append(api.fn("fmi3DoStep")(c_void_p(live), c_double(0.05 * k), c_double(0.05),
                                                 c_bool(True), *map(byref, flags), byref(last)))
    print(json.dumps({"usable": statuses, "messages": list(LOGGED)}), flush=True)
    api.free(live)


if __name__ == "__main__":
    main(*sys.argv[1:3])
