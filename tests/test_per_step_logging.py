"""Per-step log lines stay off with loggingOn alone, in both FMUs and both
FMI versions: 1000 steps of an instance made with loggingOn = true and its
default categories log nothing; naming logCalls in SetDebugLogging turns on
one line a step.  Before, the controller logged every step with loggingOn
(logCalls was among its default categories): 41 us a step against ~2 us."""
from __future__ import annotations

import itertools

import pytest
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       free)
from fmpy.fmi3 import FMU3Slave

from helpers.controller_host import GUID as CONTROLLER_GUID
from helpers.controller_host import unzipped as unzipped_controller
from helpers.paths import CONTROLLER_FMU3_PATH, CONTROLLER_FMU_PATH

_names = itertools.count()
STEP = 0.05


def _instance(fmu: str, version: str, unzipped: str, unzipped3: str, guid: str, log: list):
    identifier = "SleighController" if fmu == "controller" else "ChaplyginSleigh"
    if fmu == "controller":
        directory = unzipped_controller(CONTROLLER_FMU_PATH if version == "2" else CONTROLLER_FMU3_PATH)
        guid = CONTROLLER_GUID
    else:
        directory = unzipped if version == "2" else unzipped3
    name = f"logging{next(_names)}"
    if version == "2":
        slave = FMU2Slave(guid=guid, unzipDirectory=directory, modelIdentifier=identifier,
                          instanceName=name)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda env, inst, status, category, message: log.append((category.decode(), message.decode())))
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        slave._keep = callbacks
        slave.instantiate(callbacks=callbacks, loggingOn=True)
        slave.setupExperiment(startTime=0.0)
    else:
        slave = FMU3Slave(guid=guid, unzipDirectory=directory, modelIdentifier=identifier,
                          instanceName=name)
        slave.instantiate(loggingOn=True, logMessage=lambda env, status, category, message:
                          log.append((category.decode(), message.decode())))
    if version == "2":
        slave.enterInitializationMode()
    else:
        slave.enterInitializationMode(startTime=0.0)
    slave.exitInitializationMode()
    return slave


@pytest.mark.parametrize("fmu", ["plant", "controller"])
@pytest.mark.parametrize("version", ["2", "3"])
def test_loggingOn_alone_logs_no_per_step_line(fmu, version, unzipped, unzipped3, model_description):
    log: list[tuple[str, str]] = []
    slave = _instance(fmu, version, unzipped, unzipped3, model_description.guid, log)
    try:
        t = 0.0
        for _ in range(1000):
            slave.doStep(t, STEP)
            t += STEP
        assert log == []
        slave.setDebugLogging(True, ["logCalls"])
        for _ in range(10):
            slave.doStep(t, STEP)
            t += STEP
        assert [category for category, _ in log] == ["logCalls"] * 10
        assert all(f"fmi{version}DoStep" in message for _, message in log), log[0]
    finally:
        slave.terminate()
        slave.freeInstance()
