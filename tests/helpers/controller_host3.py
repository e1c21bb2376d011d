"""An FMI 3.0 host for the controller FMU (dist/SleighController-fmi3.fmu) with a
recording logger; expect() checks one refused call and prints its ROBUSTNESS row."""
from __future__ import annotations

import itertools

from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

from .controller_host import GUID, INTEGERS, VR

ERROR = 3
_names = itertools.count()


class Host3:
    def __init__(self, unzipped, parameters=None, stop_time=None, initialize=True):
        self.log = []
        self.fmu = FMU3Slave(guid=GUID, unzipDirectory=unzipped,
                             modelIdentifier="SleighController",
                             instanceName=f"ctrl3_{next(_names)}")
        self.fmu.instantiate(logMessage=lambda env, status, category, message: self.log.append(
            (int(status), category.decode(), message.decode())))
        if initialize:
            self.fmu.enterInitializationMode(startTime=0.0, stopTime=stop_time)
            for name, value in (parameters or {}).items():
                if name in INTEGERS:
                    self.fmu.setInt32([VR[name]], [int(value)])
                else:
                    self.fmu.setFloat64([VR[name]], [float(value)])
            self.fmu.exitInitializationMode()

    def expect(self, case, call, *words):
        self.log.clear()
        try:
            call()
            status = 0
        except FMICallException as exc:
            status = exc.status
        assert status == ERROR, (case, status, self.log)
        assert len(self.log) == 1, (case, self.log)
        got, category, message = self.log[0]
        assert got == ERROR and category == "logStatusError"
        for word in words:
            assert word in message, (case, word, message)
        print(f"ROBUSTNESS | SleighController {case} | {ERROR} | {category} | {message}")
