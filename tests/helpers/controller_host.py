"""A logging FMI 2.0 host for the controller FMU (dist/SleighController.fmu), and the
Python reference it is checked against: the harness's own controllers."""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

from fmpy import extract
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, free)

from .paths import CONTROLLER_FMU_PATH, ROOT

MODEL_DESCRIPTION = ROOT / "fmu" / "controller" / "fmi2" / "modelDescription.xml"
_ROOT = ElementTree.parse(MODEL_DESCRIPTION).getroot()
VR = {v.get("name"): int(v.get("valueReference")) for v in _ROOT.iter("ScalarVariable")}
GUID = _ROOT.get("guid")
OUTPUTS = ["tau", "theta_mean", "heading_torque", "theta_reference", "feedforward_torque"]
#: The Integer (FMI 3.0: Int32) parameters.
INTEGERS = ("law", "seed", "schedule_count", "waypoint_count")
OK, ERROR = 0, 3
_names = itertools.count()
_unzipped: dict[Path, str] = {}


@dataclass
class Record:
    status: int
    category: str
    message: str


@dataclass
class ControllerHost:
    fmu: FMU2Slave
    log: list[Record] = field(default_factory=list)
    callbacks: object = None

    def set(self, **values: float) -> None:
        reals = {k: v for k, v in values.items() if k not in INTEGERS}
        if reals:
            self.fmu.setReal([VR[k] for k in reals], [float(v) for v in reals.values()])
        for name in INTEGERS:
            if name in values:
                self.fmu.setInteger([VR[name]], [int(values[name])])

    def get(self, *names: str) -> list[float]:
        return self.fmu.getReal([VR[n] for n in names])

    def derivatives(self) -> list[float]:
        return list(self.fmu.getRealOutputDerivatives([VR["tau"], VR["tau"]], [1, 2]))

    def free(self) -> None:
        self.fmu.freeInstance()


def unzipped(path: Path = CONTROLLER_FMU_PATH) -> str:
    if path not in _unzipped:
        import tempfile

        _unzipped[path] = extract(str(path), unzipdir=tempfile.mkdtemp(prefix="ctrl-"))
    return _unzipped[path]


def make_controller(parameters: dict[str, float] | None = None, *, start_time: float = 0.0,
                    stop_time: float | None = None, initialize: bool = True,
                    path: Path = CONTROLLER_FMU_PATH) -> ControllerHost:
    fmu = FMU2Slave(guid=GUID, unzipDirectory=unzipped(path), modelIdentifier="SleighController",
                    instanceName=f"controller{next(_names)}")
    host = ControllerHost(fmu)

    def logger(env, instance, status, category, message):
        host.log.append(Record(int(status), category.decode(), message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    host.callbacks = callbacks
    fmu.instantiate(callbacks=callbacks)
    if initialize:
        if stop_time is None:
            fmu.setupExperiment(startTime=start_time)
        else:
            fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        fmu.enterInitializationMode()
        host.set(**(parameters or {}))
        fmu.exitInitializationMode()
    return host


def status_of(call) -> int:
    try:
        call()
    except FMICallException as e:
        return e.status
    return OK


def heading_signal(t: float) -> tuple[float, float]:
    """A heading and its rate with a drift and two frequencies (rad, rad/s)."""
    return (0.4 * math.sin(1.3 * t) + 0.02 * t + 0.1 * math.cos(0.37 * t + 0.5),
            0.52 * math.cos(1.3 * t) + 0.02 - 0.037 * math.sin(0.37 * t + 0.5))


def assert_refused_in_one_message(call, words, *, initialized: bool = True) -> None:
    """``call(fmu)`` on a fresh FMI 2.0 controller (in initialisation mode, or just
    instantiated) returns fmi2Error and logs exactly one message holding every one of
    ``words``; the instance is freed."""
    host = make_controller(initialize=False)
    try:
        if initialized:
            host.fmu.setupExperiment(startTime=0.0)
            host.fmu.enterInitializationMode()
        host.log.clear()
        assert status_of(lambda: call(host.fmu)) == ERROR, words
        assert len(host.log) == 1 and all(w in host.log[0].message for w in words), host.log
    finally:
        host.free()

