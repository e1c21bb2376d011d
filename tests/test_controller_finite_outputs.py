"""The controller FMU (FMI 2.0 and 3.0) never returns a non-finite value with OK.
Parameters each valid alone whose combination overflows the law's arithmetic
are refused when set (Error, one message naming them); a state whose outputs
would not be finite (huge gains times a huge heading: known only from the
inputs) makes GetReal/GetFloat64, the output derivatives and DoStep return
Discard with one message, the instance as it was.  Before: NaN torque and
infinite output derivatives with OK for heading_before = -1e308 with
heading_after = 1e308, for communication_step = 1e-300, and for ki = kp =
1e308 with theta = 1e300.

Each checked call prints "ROBUSTNESS | SleighController case | status |
category | message" (docs/make_robustness.py)."""
from __future__ import annotations

import math

import pytest
from fmpy import extract
from fmpy.fmi1 import FMICallException

from helpers.controller_host import OUTPUTS, VR, make_controller
from helpers.controller_host3 import Host3
from helpers.paths import CONTROLLER_FMU3_PATH

OK, DISCARD, ERROR = 0, 2, 3
H = 0.05


@pytest.fixture(scope="module")
def unzipped3(tmp_path_factory):
    return extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path_factory.mktemp("ctrl3")))


class Controller:
    """One controller instance of either version, statuses instead of exceptions."""

    def __init__(self, version: str, unzipped3: str):
        self.v = version
        if version == "2":
            self.host = make_controller(initialize=False)
            self.fmu = self.host.fmu
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.host = Host3(unzipped3, initialize=False)
            self.fmu = self.host.fmu
            self.fmu.enterInitializationMode(startTime=0.0)
        self.t = 0.0

    def fn(self, name: str) -> str:
        return {"set": "fmi2SetReal", "get": "fmi2GetReal", "der": "fmi2GetRealOutputDerivatives",
                "step": "fmi2DoStep", "law": "fmi2SetInteger"}[name] if self.v == "2" else \
            {"set": "fmi3SetFloat64", "get": "fmi3GetFloat64", "der": "fmi3GetOutputDerivatives",
             "step": "fmi3DoStep", "law": "fmi3SetInt32"}[name]

    def log(self) -> list[tuple[int, str, str]]:
        if self.v == "2":
            return [(r.status, r.category, r.message) for r in self.host.log]
        return list(self.host.log)

    def call(self, action, *args):
        self.host.log.clear()
        try:
            return OK, action(*args)
        except FMICallException as exc:
            return exc.status, None

    def set(self, **values):
        vrs, xs = [VR[k] for k in values], [float(x) for x in values.values()]
        return self.call(self.fmu.setReal if self.v == "2" else self.fmu.setFloat64, vrs, xs)[0]

    def set_law(self, law: int):
        return self.call(self.fmu.setInteger if self.v == "2" else self.fmu.setInt32,
                         [VR["law"]], [law])[0]

    def outputs(self):
        return self.call(self.fmu.getReal if self.v == "2" else self.fmu.getFloat64,
                         [VR[n] for n in OUTPUTS])

    def derivatives(self):
        if self.v == "2":
            return self.call(self.fmu.getRealOutputDerivatives, [VR["tau"]] * 2, [1, 2])
        return self.call(self.fmu.getOutputDerivatives, [VR["tau"]] * 2, [1, 2])

    def step(self):
        status, _ = self.call(self.fmu.doStep, self.t, H)
        if status == OK:
            self.t += H
        return status

    def time(self):
        # FMI 2.0 has no time variable: a later DoStep at self.t fails unless it is the time.
        return self.fmu.getFloat64([1000])[0] if self.v == "3" else self.t

    def free(self):
        self.fmu.freeInstance()


def expect(controller: Controller, status: int, case: str, category: str, *words: str) -> None:
    log = controller.log()
    assert len(log) == 1, (case, log)
    got, logged_category, message = log[0]
    assert got == status and logged_category == category, (case, log)
    for word in words:
        assert word in message, (case, word, message)
    print(f"ROBUSTNESS | SleighController {case} | {status} | {category} | {message}")


@pytest.mark.parametrize("version", ["2", "3"])
@pytest.mark.parametrize("values, words", [
    ({"heading_before": -1e308, "heading_after": 1e308}, ("heading_before", "heading_after")),
    ({"communication_step": 1e-300}, ("communication_step",)),
])
def test_overflowing_parameter_combinations_are_refused(version, values, words, unzipped3):
    c = Controller(version, unzipped3)
    try:
        assert c.set(forcing_amplitude=1.0) == OK
        for name, value in values.items():  # one at a time: each alone was accepted before
            status = c.set(**{name: value})
        assert status == ERROR
        case = " ".join(f"{n} = {v:g}" for n, v in values.items())
        expect(c, ERROR, f"{c.fn('set')} {case}", "logStatusError", *words)
        # Nothing changed: the instance initialises and runs with its finite outputs.
        c.fmu.exitInitializationMode()
        for _ in range(5):
            assert c.step() == OK
        status, outputs = c.outputs()
        assert status == OK and all(map(math.isfinite, outputs))
        status, derivatives = c.derivatives()
        assert status == OK and all(map(math.isfinite, derivatives))
    finally:
        c.free()


@pytest.mark.parametrize("version", ["2", "3"])
@pytest.mark.parametrize("law", [1, 2])
def test_non_finite_outputs_are_discarded(version, law, unzipped3):
    c = Controller(version, unzipped3)
    try:
        assert c.set_law(law) == OK
        assert c.set(forcing_amplitude=1.0, ki=1e308, kp=1e308) == OK
        c.fmu.exitInitializationMode()
        for k in range(10):
            assert c.set(theta=0.01 * k, omega=0.01) == OK and c.step() == OK
        status, good = c.outputs()
        assert status == OK and all(map(math.isfinite, good))
        time = c.time()
        assert c.set(theta=1e300) == OK  # a finite input, valid alone
        status, values = c.outputs()
        assert status == DISCARD, values
        expect(c, DISCARD, f"{c.fn('get')} tau with ki = kp = 1e308, theta = 1e300 (law {law})",
               "logStatusDiscard", "would not be finite", "theta = 1.0000000000000001e+300")
        status, _ = c.derivatives()
        assert status == DISCARD
        expect(c, DISCARD, f"{c.fn('der')} with ki = kp = 1e308, theta = 1e300 (law {law})",
               "logStatusDiscard", "would not be finite")
        assert c.step() == DISCARD
        expect(c, DISCARD, f"{c.fn('step')} with ki = kp = 1e308, theta = 1e300 (law {law})",
               "logStatusDiscard", "would not be finite", "the instance is as it was")
        assert c.time() == time
        # The last good state is kept: back to the earlier input, the same outputs, and on.
        assert c.set(theta=0.09, omega=0.01) == OK
        status, again = c.outputs()
        assert status == OK and again == good
        for _ in range(5):
            assert c.step() == OK
        status, outputs = c.outputs()
        assert status == OK and all(map(math.isfinite, outputs))
    finally:
        c.free()
