"""64 instances stepped from 8 threads give bit-identical results to the
same runs done serially, for the FMI 2.0 and the FMI 3.0 binaries.

The FMU is called through plain ctypes function pointers, which release the
GIL for the duration of each call, so the threads really run the C code at
the same time (instantiate, set, step, get, FMU state, free)."""
from __future__ import annotations

import ctypes
import threading
from ctypes import (POINTER, byref, c_bool, c_char_p, c_double, c_int, c_size_t, c_uint32,
                    c_void_p)
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract
from fmpy.fmi2 import (calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)
from fmpy.fmi3 import fmi3LogMessageCallback

from helpers.paths import FMU3_PATH

GUID = b"{0ec39fe8-26c5-4675-a9f0-72b7e14e3145}"
N_INSTANCES, N_THREADS, N_STEPS, STEP = 64, 8, 80, 0.5
STATE_VRS = (c_uint32 * 9)(1, 2, 3, 4, 5, 6, 7, 15, 16)
PARAM_VRS = (c_uint32 * 4)(25, 26, 1, 2)  # forcing amplitude, frequency, u, omega
TAU_VR = (c_uint32 * 1)(0)


def _setup(k: int) -> tuple[list[float], float]:
    """Instance k's start values and torque phase: all different."""
    return [1.0 + k / 64.0, 0.5 + (k % 8) / 8.0, 0.01 * k, -0.005 * k], 0.1 * k


class Fmi2:
    def __init__(self, unzipped: str):
        lib = ctypes.CDLL(str(Path(unzipped) / "binaries" / "linux64" / "ChaplyginSleigh.so"))
        lib.fmi2Instantiate.restype = c_void_p
        lib.fmi2Instantiate.argtypes = [c_char_p, c_int, c_char_p, c_char_p,
                                        POINTER(fmi2CallbackFunctions), c_int, c_int]
        lib.fmi2FreeInstance.argtypes = [c_void_p]
        lib.fmi2FreeInstance.restype = None
        for name in ("fmi2SetupExperiment", "fmi2EnterInitializationMode",
                     "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2SetReal", "fmi2GetReal",
                     "fmi2DoStep", "fmi2SetRealInputDerivatives", "fmi2GetFMUstate",
                     "fmi2SetFMUstate", "fmi2FreeFMUstate"):
            getattr(lib, name).restype = c_int
        lib.fmi2SetupExperiment.argtypes = [c_void_p, c_int, c_double, c_double, c_int, c_double]
        lib.fmi2DoStep.argtypes = [c_void_p, c_double, c_double, c_int]
        self.lib = lib
        self.errors: list[str] = []

        def logger(env, name, status, category, message):
            self.errors.append(message.decode())

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def run(self, k: int, out: np.ndarray) -> None:
        """Instantiate, run and free instance k; its outputs go into out."""
        lib = self.lib
        start, phase = _setup(k)
        c = lib.fmi2Instantiate(f"sleigh{k}".encode(), 1, GUID, b"", byref(self.callbacks), 0, 0)
        assert c
        c = c_void_p(c)
        values = (c_double * 9)()
        tau = (c_double * 1)()
        order = (c_int * 1)(1)
        rate = (c_double * 1)()
        state = c_void_p()
        ok = [lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
              lib.fmi2EnterInitializationMode(c),
              lib.fmi2SetReal(c, PARAM_VRS, c_size_t(4), (c_double * 4)(*start)),
              lib.fmi2ExitInitializationMode(c)]
        t = 0.0
        for n in range(N_STEPS):
            tau[0] = -0.3 * np.sin(0.7 * t + phase)
            ok.append(lib.fmi2SetReal(c, TAU_VR, c_size_t(1), tau))
            if k % 2:
                rate[0] = -0.21 * np.cos(0.7 * t + phase)
                ok.append(lib.fmi2SetRealInputDerivatives(c, TAU_VR, c_size_t(1), order, rate))
            if n == N_STEPS // 2:  # save, step, restore: the step is redone
                ok.append(lib.fmi2GetFMUstate(c, byref(state)))
                ok.append(lib.fmi2DoStep(c, t, STEP, 0))
                ok.append(lib.fmi2SetFMUstate(c, state))
                ok.append(lib.fmi2FreeFMUstate(c, byref(state)))
            ok.append(lib.fmi2DoStep(c, t, STEP, 1))
            t += STEP
            ok.append(lib.fmi2GetReal(c, STATE_VRS, c_size_t(9), values))
            out[n] = values[:]
        ok.append(lib.fmi2Terminate(c))
        lib.fmi2FreeInstance(c)
        assert not any(ok), (k, ok)


class Fmi3:
    def __init__(self, unzipped: str):
        lib = ctypes.CDLL(str(Path(unzipped) / "binaries" / "x86_64-linux" / "ChaplyginSleigh.so"))
        lib.fmi3InstantiateCoSimulation.restype = c_void_p
        lib.fmi3InstantiateCoSimulation.argtypes = [
            c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_bool, c_bool, c_void_p, c_size_t,
            c_void_p, fmi3LogMessageCallback, c_void_p]
        lib.fmi3FreeInstance.argtypes = [c_void_p]
        lib.fmi3FreeInstance.restype = None
        lib.fmi3EnterInitializationMode.argtypes = [c_void_p, c_bool, c_double, c_double, c_bool,
                                                    c_double]
        lib.fmi3DoStep.argtypes = [c_void_p, c_double, c_double, c_bool, POINTER(c_bool),
                                   POINTER(c_bool), POINTER(c_bool), POINTER(c_double)]
        self.lib = lib
        self.errors: list[str] = []
        self.logger = fmi3LogMessageCallback(
            lambda env, status, category, message: self.errors.append(message.decode()))

    def run(self, k: int, out: np.ndarray) -> None:
        lib = self.lib
        start, phase = _setup(k)
        c = lib.fmi3InstantiateCoSimulation(f"sleigh{k}".encode(), GUID, b"", False, False, False,
                                            False, None, 0, None, self.logger, None)
        assert c
        c = c_void_p(c)
        values = (c_double * 9)()
        tau = (c_double * 1)()
        flags = [c_bool() for _ in range(3)]
        last = c_double()
        state = c_void_p()
        ok = [lib.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0),
              lib.fmi3SetFloat64(c, PARAM_VRS, c_size_t(4), (c_double * 4)(*start), c_size_t(4)),
              lib.fmi3ExitInitializationMode(c)]
        t = 0.0
        for n in range(N_STEPS):
            tau[0] = -0.3 * np.sin(0.7 * t + phase)
            ok.append(lib.fmi3SetFloat64(c, TAU_VR, c_size_t(1), tau, c_size_t(1)))
            if n == N_STEPS // 2:
                ok.append(lib.fmi3GetFMUState(c, byref(state)))
                ok.append(lib.fmi3DoStep(c, t, STEP, False, *map(byref, flags), byref(last)))
                ok.append(lib.fmi3SetFMUState(c, state))
                ok.append(lib.fmi3FreeFMUState(c, byref(state)))
            ok.append(lib.fmi3DoStep(c, t, STEP, True, *map(byref, flags), byref(last)))
            t += STEP
            ok.append(lib.fmi3GetFloat64(c, STATE_VRS, c_size_t(9), values, c_size_t(9)))
            out[n] = values[:]
        ok.append(lib.fmi3Terminate(c))
        lib.fmi3FreeInstance(c)
        assert not any(ok), (k, ok)


def _serial(host) -> np.ndarray:
    out = np.zeros((N_INSTANCES, N_STEPS, 9))
    for k in range(N_INSTANCES):
        host.run(k, out[k])
    return out


def _threaded(host) -> np.ndarray:
    """Thread i runs instances i, i + 8, ... (all eight start together)."""
    out = np.zeros((N_INSTANCES, N_STEPS, 9))
    failures: list[BaseException] = []
    barrier = threading.Barrier(N_THREADS)

    def worker(i: int) -> None:
        try:
            barrier.wait()
            for k in range(i, N_INSTANCES, N_THREADS):
                host.run(k, out[k])
        except BaseException as exc:  # reported below, in the main thread
            failures.append(exc)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(N_THREADS)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    if failures:
        raise failures[0]
    return out


@pytest.fixture(scope="module")
def hosts(unzipped, tmp_path_factory):
    unzipped3 = extract(str(FMU3_PATH), unzipdir=str(tmp_path_factory.mktemp("fmu3c")))
    return {"fmi2": Fmi2(unzipped), "fmi3": Fmi3(unzipped3)}


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_threads_give_bit_identical_results(hosts, version):
    host = hosts[version]
    serial = _serial(host)
    threaded = _threaded(host)
    again = _threaded(host)
    assert host.errors == []
    # Every instance did something different...
    assert len({serial[k, -1, 0] for k in range(N_INSTANCES)}) == N_INSTANCES
    assert np.all(np.isfinite(serial))
    # ...and the threads reproduce it bit for bit.
    assert serial.tobytes() == threaded.tobytes()
    assert serial.tobytes() == again.tobytes()


def test_fmi2_and_fmi3_agree_where_they_should(hosts):
    """Even instances (no input derivatives) are the same in both versions."""
    a, b = _serial(hosts["fmi2"]), _serial(hosts["fmi3"])
    assert np.array_equal(a[0::2], b[0::2])
