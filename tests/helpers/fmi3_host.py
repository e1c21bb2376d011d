"""An FMI 3.0 host for the tests: fmpy's FMU3Slave/FMU3Model with a recording logger."""
from __future__ import annotations

import ctypes
import itertools
from ctypes import c_void_p
from dataclasses import dataclass, field

import numpy as np
from fmpy.fmi3 import FMU3Model, FMU3Slave

from .fmu_host import STATE_VRS, VR, record_steps

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
_names = itertools.count()


@dataclass
class Host3:
    fmu: FMU3Slave | FMU3Model
    log: list[tuple[int, str, str]] = field(default_factory=list)

    @property
    def c(self):
        return self.fmu.component

    def raw(self, name: str, *args) -> int:
        """Call an FMI function directly (no argtypes: pass ctypes values),
        returning its status."""
        fn = getattr(ctypes.CDLL(self.fmu.dll._name), name)
        fn.restype = ctypes.c_int
        return fn(c_void_p(self.fmu.component), *args)

    def states(self) -> np.ndarray:
        return np.array(self.fmu.getFloat64(STATE_VRS))

    def errors(self) -> list[str]:
        return [m for s, _c, m in self.log if s >= DISCARD]


def robustness(case: str, record) -> None:
    """One row of docs/robustness.md (collected by docs/make_robustness.py)."""
    status, category, message = record
    print(f"ROBUSTNESS | {case} | {status} | {category} | {message}")


def make_host3(unzipped3, md3, kind="CS", start=None, initialize=True, start_time=0.0) -> Host3:
    cls = FMU3Slave if kind == "CS" else FMU3Model
    fmu = cls(guid=md3.guid, unzipDirectory=unzipped3, modelIdentifier="ChaplyginSleigh",
              instanceName=f"sleigh3_{next(_names)}")
    host = Host3(fmu=fmu)

    def logger(env, status, category, message):
        host.log.append((int(status), category.decode(), message.decode()))

    fmu.instantiate(logMessage=logger)
    if initialize:
        fmu.enterInitializationMode(startTime=start_time)
        if start:
            fmu.setFloat64([VR[k] for k in start], list(start.values()))
        fmu.exitInitializationMode()
        if kind == "ME":
            fmu.updateDiscreteStates()
            fmu.enterContinuousTimeMode()
    return host


def run_cs3(host: Host3, stop_time: float, step: float, tau=None, start_time: float = 0.0):
    """Step an FMI 3.0 CS instance; tau(t) is held over each step (FMI 3.0
    has no input derivatives)."""
    def set_input(t: float) -> None:
        host.fmu.setFloat64([VR["tau"]], [tau(t)])

    return record_steps(host, stop_time, step, None if tau is None else set_input, start_time)
