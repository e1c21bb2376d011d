"""Set one start value of any of the project's FMUs (FMI 2.0 or 3.0) through fmpy, in
initialization mode, and report whether the FMU accepted it: the status of the set call
and of fmi*ExitInitializationMode, and what the FMU logged.  A fresh instance per value."""
from __future__ import annotations

import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from helpers.fmi2_callbacks import recording_callbacks

OK, ERROR = 0, 3
#: Integer start values a variable's bound needs beside it (the controller's waypoints are
#: followed by law 2 only: its fmi*ExitInitializationMode refuses waypoint_count > 0 else).
CONTEXT = {"waypoint_count": {"law": 2}}


@dataclass(frozen=True)
class Outcome:
    status: int          # the first status above OK, or OK
    function: str        # the call that returned it ("" when every call was OK)
    log: tuple[tuple[int, str, str], ...]   # (status, category, message) logged


@lru_cache(maxsize=None)
def model(path: Path):
    """(model description, unzipped folder) of the FMU at ``path``."""
    return (read_model_description(str(path)),
            extract(str(path), unzipdir=tempfile.mkdtemp(prefix="sleigh-probe-")))


def probe(path: Path, name: str, value: float | int) -> Outcome:
    """Set ``name`` to ``value`` in initialization mode, then exit it."""
    md, unzipped = model(path)
    variable = next(v for v in md.modelVariables if v.name == name)
    log: list[tuple[int, str, str]] = []
    instance = "probe"  # one at a time; a fixed name keeps the logged messages the same
    v3 = md.fmiVersion.startswith("3")
    vr_of = {v.name: v.valueReference for v in md.modelVariables}
    cls = FMU3Slave if v3 else FMU2Slave
    fmu = cls(guid=md.guid, unzipDirectory=unzipped, instanceName=instance,
              modelIdentifier=md.coSimulation.modelIdentifier)
    if v3:
        def logger3(env, status, category, message):
            log.append((int(status), category.decode(), message.decode()))

        fmu.instantiate(logMessage=logger3)
        setter = {"Float64": "setFloat64", "Int32": "setInt32"}[variable.type]
        calls = [("fmi3EnterInitializationMode", lambda: fmu.enterInitializationMode(startTime=0.0)),
                 *[(f"fmi3SetInt32 {k}", lambda k=k, x=x: fmu.setInt32([vr_of[k]], [x]))
                   for k, x in CONTEXT.get(name, {}).items()],
                 (f"fmi3S{setter[1:]}", lambda: getattr(fmu, setter)([variable.valueReference], [value])),
                 ("fmi3ExitInitializationMode", fmu.exitInitializationMode)]
    else:
        callbacks = recording_callbacks(log)
        fmu.instantiate(callbacks=callbacks)
        setter = {"Real": "setReal", "Integer": "setInteger"}[variable.type]
        calls = [("fmi2SetupExperiment", lambda: fmu.setupExperiment(startTime=0.0)),
                 ("fmi2EnterInitializationMode", fmu.enterInitializationMode),
                 *[(f"fmi2SetInteger {k}", lambda k=k, x=x: fmu.setInteger([vr_of[k]], [x]))
                   for k, x in CONTEXT.get(name, {}).items()],
                 (f"fmi2{setter[0].upper()}{setter[1:]}",
                  lambda: getattr(fmu, setter)([variable.valueReference], [value])),
                 ("fmi2ExitInitializationMode", fmu.exitInitializationMode)]
    status, function = OK, ""
    try:
        for function_name, call in calls:
            try:
                call()
            except FMICallException as exc:
                status, function = exc.status, function_name
                break
        if status == OK:
            fmu.terminate()
    finally:
        fmu.freeInstance()
    return Outcome(status, function, tuple(log))
