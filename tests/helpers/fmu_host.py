"""A minimal FMI 2.0 host for the tests: fmpy's FMU2Slave/FMU2Model with a
logger that records every message, and helpers for stepping."""
from __future__ import annotations

import itertools
from pathlib import Path
from xml.etree import ElementTree
from ctypes import c_void_p
from dataclasses import dataclass, field

import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)
from fmpy.fmi2 import calloc, free  # the C allocator fmpy itself uses

STATES = ["u", "omega", "theta", "x", "y", "phi", "phi_dot"]
# Value references from the model description, not copies.
_XML = Path(__file__).resolve().parents[2] / "fmu" / "modelDescription.xml"
VR = {v.get("name"): int(v.get("valueReference"))
      for v in ElementTree.parse(_XML).getroot().iter("ScalarVariable")}
STATE_VRS = [VR[s] for s in STATES]
OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3

_names = itertools.count()


@dataclass
class LogRecord:
    status: int
    category: str
    message: str


@dataclass
class Host:
    """One FMU instance plus the log messages it sent."""
    fmu: FMU2Slave | FMU2Model
    log: list[LogRecord] = field(default_factory=list)
    callbacks: fmi2CallbackFunctions | None = None

    @property
    def c(self) -> c_void_p:
        return self.fmu.component

    def get(self, *names: str) -> np.ndarray:
        return np.array(self.fmu.getReal([VR[n] for n in names]))

    def states(self) -> np.ndarray:
        return np.array(self.fmu.getReal(STATE_VRS))

    def errors(self) -> list[LogRecord]:
        return [r for r in self.log if r.status >= DISCARD]

    def clear_log(self) -> None:
        self.log.clear()

    def free(self) -> None:
        self.fmu.freeInstance()


def make_host(unzipped: str, model_description, kind: str = "CS",
              start: dict[str, float] | None = None, initialize: bool = True,
              start_time: float = 0.0) -> Host:
    """Instantiate, set start values, and (optionally) initialise."""
    cls = FMU2Slave if kind == "CS" else FMU2Model
    name = f"sleigh{next(_names)}"
    fmu = cls(guid=model_description.guid, unzipDirectory=unzipped,
              modelIdentifier="ChaplyginSleigh", instanceName=name)
    host = Host(fmu=fmu)

    def logger(env, instance, status, category, message):
        host.log.append(LogRecord(int(status), category.decode(), message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    host.callbacks = callbacks
    fmu.instantiate(callbacks=callbacks)
    if initialize:
        initialize_with(host, start or {}, start_time)
    return host


def initialize_with(host: Host, start: dict[str, float], start_time: float = 0.0,
                    reset: bool = False) -> None:
    """(fmi2Reset,) set up, set the start values by name, initialise."""
    fmu = host.fmu
    if reset:
        fmu.reset()
    fmu.setupExperiment(startTime=start_time)
    fmu.enterInitializationMode()
    if start:
        fmu.setReal([VR[k] for k in start], list(start.values()))
    fmu.exitInitializationMode()


def status_of(call) -> int:
    """Run an fmpy call; return the FMI status it produced."""
    try:
        call()
    except FMICallException as e:
        return e.status
    return OK


def record_steps(host, stop_time: float, step: float, set_input=None,
                 start_time: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Step any CS instance with .states() and .fmu.doStep (FMI 2.0 or 3.0)
    from start_time to stop_time; set_input(t) runs before each step.

    Returns (times, states) at every communication point, start included.
    """
    n = int(round((stop_time - start_time) / step))
    times = start_time + step * np.arange(n + 1)
    out = np.empty((n + 1, len(STATES)))
    out[0] = host.states()
    t = start_time
    for k in range(n):
        if set_input is not None:
            set_input(t)
        host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        t = times[k + 1]
        out[k + 1] = host.states()
    return times, out


def run_cs(host: Host, stop_time: float, step: float, tau=None, derivative_order: int = 0,
           start_time: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Step an FMI 2.0 CS instance; tau(t) -> (value, d1, d2) optional external
    input, passed with its first derivative_order derivatives."""
    def set_input(t: float) -> None:
        value, d1, d2 = tau(t)
        host.fmu.setReal([VR["tau"]], [value])
        if derivative_order >= 1:
            host.fmu.setRealInputDerivatives([VR["tau"]] * derivative_order,
                                             [1, 2][:derivative_order],
                                             [d1, d2][:derivative_order])

    return record_steps(host, stop_time, step, None if tau is None else set_input, start_time)
