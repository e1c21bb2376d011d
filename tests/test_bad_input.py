"""Every kind of bad input: each call must return the right status (fmi2Error
= 3, or fmi2Discard = 2 for an integrator failure), log one message in
logStatusError / logStatusDiscard that names the problem, change nothing, and
leave the process (and, where FMI allows, the instance) usable: a correct run
afterwards is bit-identical to that of an undisturbed instance.

Each checked call prints a line "ROBUSTNESS | case | status | category |
message" (pytest -s) from which docs/robustness.md is made."""
from __future__ import annotations

import math
import re
from ctypes import byref

import numpy as np
import pytest
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2Boolean, fmi2CallbackFunctions, fmi2EventInfo,
                       fmi2FMUstate, fmi2Integer, fmi2Real, fmi2String, fmi2ValueReference)

from helpers.fmi2_callbacks import recording_callbacks
from helpers.fmu_host import DISCARD, ERROR, OK, STATES, VR, initialize_with, make_host, status_of

START = {"forcing_amplitude": 2.0}
H = 0.1
CATEGORY = {ERROR: "logStatusError", DISCARD: "logStatusDiscard"}
PARAMETERS = ["m", "I", "I_r", "b", "c", "forcing_amplitude", "forcing_frequency",
              "forcing_phase", "rel_tol", "abs_tol"]
DEFAULTS = {"m": 1.0, "I": 1.0, "I_r": 0.5, "b": 1.0, "c": 0.5, "forcing_amplitude": 0.0,
            "forcing_frequency": 1.0, "forcing_phase": 0.0, "rel_tol": 1e-10, "abs_tol": 1e-12}
OUTPUTS = list(range(17))


# ------------------------------------------------------------------ helpers

def expect(host, case, call, status, *words):
    """call() returns `status` and logs exactly one message of the matching
    category that contains every one of `words`."""
    host.clear_log()
    got = status_of(call)
    assert got == status, (case, got, [r.message for r in host.log])
    assert len(host.log) == 1, (case, host.log)
    record = host.log[0]
    assert record.status == status and record.category == CATEGORY[status], (case, record)
    for w in words:
        assert w in record.message, (case, w, record.message)
    print(f"ROBUSTNESS | {case} | {status} | {record.category} | {record.message}")
    return record.message


def steps(host, t, n=5, h=H):
    out = []
    for _ in range(n):
        host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = round(t + h, 12)
        out.append(host.fmu.getReal(OUTPUTS))
    return t, np.array(out).tobytes()


@pytest.fixture
def new(unzipped, model_description):
    hosts = []

    def factory(kind="CS", start=START, initialize=True, start_time=0.0):
        h = make_host(unzipped, model_description, kind, start=start, initialize=initialize,
                      start_time=start_time)
        hosts.append(h)
        return h
    yield factory
    for h in hosts:
        h.free()


@pytest.fixture
def undisturbed(new):
    """The outputs of 5 steps from t = 0.5 of an instance nobody disturbed."""
    host = new()
    t, _ = steps(host, 0.0)
    return steps(host, t)[1]


def in_initialization(new, kind="CS", start=None):
    host = new(kind, initialize=False)
    host.fmu.setupExperiment(startTime=0.0)
    host.fmu.enterInitializationMode()
    if start:
        host.fmu.setReal([VR[k] for k in start], list(start.values()))
    return host


# -------------------------------------------------------- non-finite values

@pytest.mark.parametrize("name", ["tau"] + STATES + PARAMETERS)
def test_non_finite_set_real_is_refused(new, undisturbed, name):
    host = in_initialization(new, start=START)
    before = host.get(name)[0]
    for bad in (math.nan, math.inf, -math.inf):
        expect(host, f"fmi2SetReal {name} = {bad} (initialization mode)",
               lambda: host.fmu.setReal([VR[name]], [bad]), ERROR,
               f"fmi2SetReal: {name} = {bad:g} is not finite; nothing was set")
        assert host.get(name)[0] == before
    host.fmu.exitInitializationMode()
    t, _ = steps(host, 0.0)
    assert steps(host, t)[1] == undisturbed


def test_set_real_is_all_or_nothing(new, undisturbed):
    """A bad value anywhere in the array: none of the values is stored."""
    host = in_initialization(new, start=START)
    vrs = [VR["m"], VR["c"], VR["u"], VR["tau"]]
    before = host.fmu.getReal(vrs)
    expect(host, "fmi2SetReal [m, c, u, tau] = [2, 0.1, 1, nan]",
           lambda: host.fmu.setReal(vrs, [2.0, 0.1, 1.0, math.nan]), ERROR, "tau = nan")
    expect(host, "fmi2SetReal [m, vr 99] = [2, 1]",
           lambda: host.fmu.setReal([VR["m"], 99], [2.0, 1.0]), ERROR,
           "no Real variable has value reference 99")
    assert host.fmu.getReal(vrs) == before
    host.fmu.exitInitializationMode()
    t, _ = steps(host, 0.0)
    assert steps(host, t)[1] == undisturbed


def test_non_finite_input_during_the_simulation_is_refused(new, undisturbed):
    host = new()
    t, _ = steps(host, 0.0)
    for bad in (math.nan, math.inf):
        expect(host, f"fmi2SetReal tau = {bad} (step complete)",
               lambda: host.fmu.setReal([VR["tau"]], [bad]), ERROR, f"tau = {bad} is not finite")
    assert host.get("tau")[0] == 0.0
    assert steps(host, t)[1] == undisturbed


def test_non_finite_input_derivative_is_refused(new):
    """Only the valid rate survives: the result equals that of an instance that
    was given just the valid calls."""
    host, clean = new(), new()
    for h in (host, clean):
        h.fmu.setReal([VR["tau"]], [0.2])
        h.fmu.setRealInputDerivatives([VR["tau"]], [1], [0.5])
    cases = [([1], [math.nan], "derivative 1 of tau = nan"),
             ([2], [math.inf], "derivative 2 of tau = inf"),
             ([1, 2], [0.1, -math.inf], "derivative 2 of tau = -inf")]
    for order, value, words in cases:
        expect(host, f"fmi2SetRealInputDerivatives order {order} = {value}",
               lambda: host.fmu.setRealInputDerivatives([VR["tau"]] * len(order), order, value),
               ERROR, words, "is not finite; nothing was set")
    expect(host, "fmi2SetRealInputDerivatives order 3",
           lambda: host.fmu.setRealInputDerivatives([VR["tau"]], [3], [1.0]), ERROR,
           "order 3 of tau not supported (1 or 2)")
    expect(host, "fmi2SetRealInputDerivatives order 0",
           lambda: host.fmu.setRealInputDerivatives([VR["tau"]], [0], [1.0]), ERROR,
           "order 0 of tau not supported")
    expect(host, "fmi2SetRealInputDerivatives of u (vr 1, not an input)",
           lambda: host.fmu.setRealInputDerivatives([VR["u"]], [1], [1.0]), ERROR,
           "value reference 1 is not an input")
    assert steps(host, 0.0, 10)[1] == steps(clean, 0.0, 10)[1]


# ------------------------------------------------------ invalid parameters

INVALID = [("m", 0.0), ("m", -1.0), ("I", -1e-9), ("I_r", 0.0), ("I_r", -0.5), ("b", -0.5),
           ("c", -1e-3), ("rel_tol", 0.0), ("rel_tol", -1e-10), ("abs_tol", -1e-12)]


@pytest.mark.parametrize("name, value", INVALID)
def test_invalid_parameter_is_refused_at_exit_initialization(new, undisturbed, name, value):
    host = in_initialization(new, start=dict(START, **{name: value}))
    expect(host, f"fmi2ExitInitializationMode with {name} = {value}",
           host.fmu.exitInitializationMode, ERROR,
           f"fmi2ExitInitializationMode: invalid parameter: {name} must")
    # still in initialization mode: fix it and carry on
    host.fmu.setReal([VR[name]], [DEFAULTS[name]])
    host.fmu.exitInitializationMode()
    t, _ = steps(host, 0.0)
    assert steps(host, t)[1] == undisturbed


def test_each_invalid_parameter_is_named_in_turn(new):
    host = in_initialization(new, start={"m": -1.0, "c": -1.0})
    expect(host, "exit with m = -1 and c = -1", host.fmu.exitInitializationMode, ERROR,
           "m must be finite and > 0")
    host.fmu.setReal([VR["m"]], [2.0])
    expect(host, "exit with c = -1 (m fixed)", host.fmu.exitInitializationMode, ERROR,
           "c must be finite and >= 0")
    host.fmu.setReal([VR["c"]], [0.0])
    host.fmu.exitInitializationMode()


@pytest.mark.parametrize("name", ["I", "b", "c", "abs_tol"])
def test_boundary_values_are_valid(new, name):
    """The bounds themselves (I = b = c = abs_tol = 0) are accepted and
    simulate; abs_tol = 0 (pure relative error control) gives the default
    tolerances' result to 1e-7."""
    host = new(start=dict(START, **{name: 0.0}))
    t = 0.0
    for _ in range(50):
        host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.2)
        t = round(t + 0.2, 12)
    assert np.all(np.isfinite(host.states()))
    assert host.errors() == []
    if name == "abs_tol":
        ref = new()
        ref.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=10.0)
        assert np.max(np.abs(host.states() - ref.states())) < 1e-7


def test_bad_setup_experiment_is_refused(new, undisturbed):
    host = new(initialize=False)
    f = host.fmu.fmi2SetupExperiment
    cases = [("tolerance nan", (1, math.nan, 0.0, 0, 0.0), "tolerance nan must be finite and > 0"),
             ("tolerance 0", (1, 0.0, 0.0, 0, 0.0), "tolerance 0 must be finite and > 0"),
             ("tolerance -1e-6", (1, -1e-6, 0.0, 0, 0.0), "tolerance -1e-06"),
             ("startTime inf", (0, 0.0, math.inf, 0, 0.0), "startTime inf is not finite"),
             ("startTime nan", (0, 0.0, math.nan, 0, 0.0), "startTime nan is not finite"),
             ("stopTime 1 < startTime 2", (0, 0.0, 2.0, 1, 1.0), "stopTime 1 is before startTime 2"),
             ("stopTime nan", (0, 0.0, 0.0, 1, math.nan), "stopTime nan is not finite")]
    for case, args, words in cases:
        expect(host, f"fmi2SetupExperiment {case}", lambda: f(host.c, *args), ERROR, words)
    host.fmu.setupExperiment(startTime=0.0)
    host.fmu.enterInitializationMode()
    host.fmu.setReal([VR["forcing_amplitude"]], [2.0])
    host.fmu.exitInitializationMode()
    t, _ = steps(host, 0.0)
    assert steps(host, t)[1] == undisturbed


# ------------------------------------------- value references and types

def test_unknown_value_references_are_refused(new, undisturbed):
    host = new()
    t, _ = steps(host, 0.0)
    for vr in (17, 19, 35, 99, 2**32 - 1):
        expect(host, f"fmi2GetReal vr {vr}", lambda: host.fmu.getReal([vr]), ERROR,
               f"no Real variable has value reference {vr}")
        expect(host, f"fmi2SetReal vr {vr}", lambda: host.fmu.setReal([vr], [0.0]), ERROR,
               f"no Real variable has value reference {vr}")
    # a partly valid request writes nothing
    vr = (fmi2ValueReference * 2)(VR["u"], 99)
    value = (fmi2Real * 2)(-7.0, -7.0)
    expect(host, "fmi2GetReal [u, 99]",
           lambda: host.fmu.fmi2GetReal(host.c, vr, 2, value), ERROR, "value reference 99")
    assert list(value) == [-7.0, -7.0]
    dd = host.fmu.getDirectionalDerivative
    expect(host, "fmi2GetDirectionalDerivative unknown vr 99",
           lambda: dd([99], [VR["u"]], [1.0]), ERROR, "unknown 99 is not a derivative, state or output")
    expect(host, "fmi2GetDirectionalDerivative unknown m (parameter)",
           lambda: dd([VR["m"]], [VR["u"]], [1.0]), ERROR, "unknown 20 is not a derivative, state or output")
    expect(host, "fmi2GetDirectionalDerivative known m (parameter)",
           lambda: dd([VR["der(u)"]], [VR["m"]], [1.0]), ERROR, "known 20 is not a continuous state or input")
    expect(host, "fmi2GetDirectionalDerivative known der(u)",
           lambda: dd([VR["der(u)"]], [VR["der(u)"]], [1.0]), ERROR, "known 8 is not a continuous state or input")
    expect(host, "fmi2GetDirectionalDerivative seed nan",
           lambda: dd([VR["der(u)"]], [VR["u"]], [math.nan]), ERROR, "for u is not finite")
    rod = host.fmu.getRealOutputDerivatives
    for vr in (99, VR["m"], VR["der(u)"], VR["tau"]):
        expect(host, f"fmi2GetRealOutputDerivatives vr {vr}", lambda: rod([vr], [1]), ERROR,
               f"value reference {vr} is not an output")
    expect(host, "fmi2GetRealOutputDerivatives order 2", lambda: rod([VR["u"]], [2]), ERROR,
           "order 2 of u not supported (maxOutputDerivativeOrder is 1)")
    assert steps(host, t)[1] == undisturbed


@pytest.mark.parametrize("function, array", [
    ("fmi2GetInteger", fmi2Integer), ("fmi2GetBoolean", fmi2Boolean), ("fmi2GetString", fmi2String),
    ("fmi2SetInteger", fmi2Integer), ("fmi2SetBoolean", fmi2Boolean), ("fmi2SetString", fmi2String)])
def test_wrong_type_is_refused(new, undisturbed, function, array):
    host = new()
    t, _ = steps(host, 0.0)
    call = getattr(host.fmu, function)
    kind = function[7:]
    for vr in (VR["tau"], VR["u"], 99):
        vrs, values = (fmi2ValueReference * 1)(vr), (array * 1)()
        expect(host, f"{function} vr {vr}", lambda: call(host.c, vrs, 1, values), ERROR,
               f"{function}: no {kind} variable has value reference {vr} (this FMU has only Real variables)")
    assert call(host.c, None, 0, None) == OK  # an empty request is fine
    assert steps(host, t)[1] == undisturbed


def test_setting_what_cannot_be_set_now_is_refused(new, undisturbed):
    host = new()
    t, _ = steps(host, 0.0)
    for name in PARAMETERS:
        before = host.get(name)[0]
        expect(host, f"fmi2SetReal {name} in step complete",
               lambda: host.fmu.setReal([VR[name]], [before * 2 + 1]), ERROR,
               f"{name}: a fixed parameter cannot be set after initialization in step complete")
        assert host.get(name)[0] == before
    for name in STATES:
        expect(host, f"fmi2SetReal {name} in step complete",
               lambda: host.fmu.setReal([VR[name]], [1.0]), ERROR,
               f"{name}: an output can only be set (as a start value) before initialization ends")
    for name in ("der(u)", "der(phi_dot)", "kinetic_energy", "constraint_force"):
        expect(host, f"fmi2SetReal {name}", lambda: host.fmu.setReal([VR[name]], [1.0]), ERROR,
               f"{name}: a calculated variable cannot be set")
    assert steps(host, t)[1] == undisturbed
    # in initialization mode too, for calculated variables
    init = in_initialization(new)
    expect(init, "fmi2SetReal der(x) in initialization mode",
           lambda: init.fmu.setReal([VR["der(x)"]], [1.0]), ERROR, "a calculated variable cannot be set")
    # and in model exchange, after initialization
    me = new("ME")
    expect(me, "fmi2SetReal m in event mode (ME)", lambda: me.fmu.setReal([VR["m"]], [2.0]), ERROR,
           "a fixed parameter cannot be set after initialization in event mode")
    me.fmu.enterContinuousTimeMode()
    expect(me, "fmi2SetReal u in continuous-time mode (ME)",
           lambda: me.fmu.setReal([VR["u"]], [2.0]), ERROR,
           "u: an output can only be set (as a start value) before initialization ends in continuous-time mode")
    # an input after the end
    host.fmu.terminate()
    expect(host, "fmi2SetReal tau in terminated", lambda: host.fmu.setReal([VR["tau"]], [1.0]), ERROR,
           "tau: an input cannot be set after a discarded step or fmi2Terminate in terminated")


# ------------------------------------------------------------ NULL pointers

def _cs_null_calls(host):
    f, c = host.fmu, host.c
    state = fmi2FMUstate()
    f.fmi2GetFMUstate(c, byref(state))
    host.saved = state
    return {
        "fmi2SetReal(vr=NULL, value=NULL)": (lambda: f.fmi2SetReal(c, None, 1, None), "NULL array"),
        "fmi2GetReal(vr=NULL, value=NULL)": (lambda: f.fmi2GetReal(c, None, 1, None), "NULL array"),
        "fmi2GetReal(value=NULL)": (lambda: f.fmi2GetReal(c, (fmi2ValueReference * 1)(1), 1, None),
                                    "NULL array"),
        "fmi2GetInteger(NULL)": (lambda: f.fmi2GetInteger(c, None, 1, None), "NULL array"),
        "fmi2SetString(NULL)": (lambda: f.fmi2SetString(c, None, 1, None), "NULL array"),
        "fmi2SetRealInputDerivatives(NULL)": (lambda: f.fmi2SetRealInputDerivatives(c, None, 1, None, None),
                                              "NULL array"),
        "fmi2GetRealOutputDerivatives(NULL)": (lambda: f.fmi2GetRealOutputDerivatives(c, None, 1, None, None),
                                               "NULL array"),
        "fmi2GetDirectionalDerivative(NULL)": (
            lambda: f.fmi2GetDirectionalDerivative(c, None, 1, None, 1, None, None), "NULL array"),
        "fmi2GetFMUstate(NULL)": (lambda: f.fmi2GetFMUstate(c, None), "FMUstate is NULL"),
        "fmi2SetFMUstate(NULL)": (lambda: f.fmi2SetFMUstate(c, None), "FMUstate is NULL"),
        "fmi2FreeFMUstate(NULL)": (lambda: f.fmi2FreeFMUstate(c, None), "FMUstate is NULL"),
        "fmi2SerializedFMUstateSize(NULL, NULL)": (
            lambda: f.fmi2SerializedFMUstateSize(c, None, None), "NULL FMUstate or size"),
        "fmi2SerializedFMUstateSize(state, NULL)": (
            lambda: f.fmi2SerializedFMUstateSize(c, state, None), "NULL FMUstate or size"),
        "fmi2SerializeFMUstate(state, NULL buffer)": (
            lambda: f.fmi2SerializeFMUstate(c, state, None, 1000), "NULL FMUstate or buffer"),
        "fmi2DeSerializeFMUstate(NULL, NULL)": (
            lambda: f.fmi2DeSerializeFMUstate(c, None, 220, None), "NULL buffer or FMUstate"),
        "fmi2GetStatus(value=NULL)": (lambda: f.fmi2GetStatus(c, 0, None), "value is NULL"),
        "fmi2GetRealStatus(value=NULL)": (lambda: f.fmi2GetRealStatus(c, 2, None), "value is NULL"),
        "fmi2GetBooleanStatus(value=NULL)": (lambda: f.fmi2GetBooleanStatus(c, 3, None), "value is NULL"),
        "fmi2GetStringStatus(value=NULL)": (lambda: f.fmi2GetStringStatus(c, 1, None), "value is NULL"),
        "fmi2SetDebugLogging(categories=NULL)": (lambda: f.fmi2SetDebugLogging(c, 1, 1, None),
                                                 "categories is NULL"),
        "fmi2SetDebugLogging(categories[0]=NULL)": (
            lambda: f.fmi2SetDebugLogging(c, 1, 1, (fmi2String * 1)(None)), "category 0 is NULL"),
    }


def test_null_pointers_are_refused_cs(new, undisturbed):
    host = new()
    t, _ = steps(host, 0.0)
    for case, (call, words) in _cs_null_calls(host).items():
        expect(host, case, call, ERROR, case.split("(")[0], words)
    host.fmu.freeFMUstate(host.saved)
    assert steps(host, t)[1] == undisturbed


def test_null_pointers_are_refused_me(new):
    host = new("ME")
    host.fmu.enterContinuousTimeMode()
    f, c = host.fmu, host.c
    x = np.array([0.3, -0.7, 0.4, 1.0, 2.0, 0.1, 0.9])
    f.setContinuousStates(np.ctypeslib.as_ctypes(x), 7)
    calls = {
        "fmi2SetContinuousStates(NULL)": (lambda: f.fmi2SetContinuousStates(c, None, 7), "array is NULL"),
        "fmi2GetContinuousStates(NULL)": (lambda: f.fmi2GetContinuousStates(c, None, 7), "array is NULL"),
        "fmi2GetDerivatives(NULL)": (lambda: f.fmi2GetDerivatives(c, None, 7), "array is NULL"),
        "fmi2GetNominalsOfContinuousStates(NULL)": (
            lambda: f.fmi2GetNominalsOfContinuousStates(c, None, 7), "array is NULL"),
        "fmi2CompletedIntegratorStep(NULL, NULL)": (
            lambda: f.fmi2CompletedIntegratorStep(c, 1, None, None), "NULL output argument"),
    }
    for case, (call, words) in calls.items():
        expect(host, case, call, ERROR, case.split("(")[0], words)
    f.enterEventMode()
    expect(host, "fmi2NewDiscreteStates(NULL)", lambda: f.fmi2NewDiscreteStates(c, None), ERROR,
           "NULL output argument")
    f.enterContinuousTimeMode()
    assert np.array_equal(host.states(), x)
    assert f.completedIntegratorStep() == (False, False)


def test_null_instance_is_refused_without_a_crash(new):
    """With no instance there is nobody to log to: fmi2Error only."""
    host = new()
    f = host.fmu
    value = (fmi2Real * 1)()
    vr = (fmi2ValueReference * 1)(1)
    state = fmi2FMUstate()
    calls = [lambda: f.fmi2DoStep(None, 0.0, 0.1, 1), lambda: f.fmi2GetReal(None, vr, 1, value),
             lambda: f.fmi2SetReal(None, vr, 1, value), lambda: f.fmi2Terminate(None),
             lambda: f.fmi2Reset(None), lambda: f.fmi2ExitInitializationMode(None),
             lambda: f.fmi2GetFMUstate(None, byref(state)),
             lambda: f.fmi2SetDebugLogging(None, 1, 0, None),
             lambda: f.fmi2GetDirectionalDerivative(None, vr, 1, vr, 1, value, value)]
    for call in calls:
        host.clear_log()
        assert status_of(call) == ERROR
        assert host.log == []
    f.fmi2FreeInstance(None)  # a no-op
    print("ROBUSTNESS | any function with fmi2Component NULL | 3 | (none) | (no instance to log to)")
    host.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


# ---------------------------------------------------------- calls out of order

def test_co_simulation_calls_out_of_order(new, undisturbed):
    host = new(initialize=False)
    f = host.fmu
    expect(host, "fmi2DoStep in instantiated", lambda: f.doStep(0.0, H), ERROR,
           "fmi2DoStep: not allowed in instantiated")
    expect(host, "fmi2GetReal in instantiated", lambda: f.getReal([1]), ERROR,
           "fmi2GetReal: not allowed in instantiated")
    expect(host, "fmi2ExitInitializationMode in instantiated", f.exitInitializationMode, ERROR,
           "fmi2ExitInitializationMode: not allowed in instantiated")
    expect(host, "fmi2Terminate in instantiated", f.terminate, ERROR, "fmi2Terminate: not allowed")
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    expect(host, "fmi2EnterInitializationMode twice", f.enterInitializationMode, ERROR,
           "fmi2EnterInitializationMode: not allowed in initialization mode")
    expect(host, "fmi2SetupExperiment in initialization mode", lambda: f.setupExperiment(startTime=0.0),
           ERROR, "fmi2SetupExperiment: not allowed in initialization mode")
    expect(host, "fmi2DoStep in initialization mode", lambda: f.doStep(0.0, H), ERROR,
           "fmi2DoStep: not allowed in initialization mode")
    expect(host, "fmi2GetRealOutputDerivatives in initialization mode",
           lambda: f.getRealOutputDerivatives([1], [1]), ERROR, "not allowed in initialization mode")
    f.setReal([VR["forcing_amplitude"]], [2.0])
    f.exitInitializationMode()
    expect(host, "fmi2ExitInitializationMode twice", f.exitInitializationMode, ERROR,
           "fmi2ExitInitializationMode: not allowed in step complete")
    expect(host, "fmi2EnterInitializationMode after initialization", f.enterInitializationMode, ERROR,
           "not allowed in step complete")
    expect(host, "fmi2CancelStep", f.cancelStep, ERROR, "nothing to cancel")
    t, _ = steps(host, 0.0)
    assert steps(host, t)[1] == undisturbed
    f.terminate()
    expect(host, "fmi2DoStep after fmi2Terminate", lambda: f.doStep(1.0, H), ERROR,
           "fmi2DoStep: not allowed in terminated")
    expect(host, "fmi2Terminate twice", f.terminate, ERROR, "fmi2Terminate: not allowed in terminated")
    assert f.getReal([1]) == [host.get("u")[0]]  # getters still work after terminate
    # fmi2Reset from anywhere: a new run equals a fresh one
    f.reset()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.setReal([VR["forcing_amplitude"]], [2.0])
    f.exitInitializationMode()
    t, _ = steps(host, 0.0)
    assert steps(host, t)[1] == undisturbed


def test_status_queries_of_the_wrong_kind(new):
    host = new()
    f = host.fmu
    expect(host, "fmi2GetStatus(fmi2LastSuccessfulTime)", lambda: f.getStatus(2), ERROR,
           "status kind 2 is not an fmi2Status")
    expect(host, "fmi2GetRealStatus(fmi2DoStepStatus)", lambda: f.getRealStatus(0), ERROR,
           "status kind 0 is not a Real status")
    expect(host, "fmi2GetIntegerStatus(any)", lambda: f.getIntegerStatus(0), ERROR,
           "is not an Integer status")
    expect(host, "fmi2GetBooleanStatus(fmi2DoStepStatus)", lambda: f.getBooleanStatus(0), ERROR,
           "status kind 0 is not a Boolean status")
    expect(host, "fmi2GetStringStatus(fmi2DoStepStatus)", lambda: f.getStringStatus(0), ERROR,
           "status kind 0 is not a String status")
    assert f.getStatus(0) == OK and f.getBooleanStatus(3) is False
    assert f.getRealStatus(2) == 0.0
    expect(host, "fmi2SetDebugLogging unknown category",
           lambda: f.setDebugLogging(True, ["logStatusError", "logEverything"]), ERROR,
           'unknown log category "logEverything"')
    f.setDebugLogging(True, ["logCalls"])
    host.clear_log()
    f.doStep(0.0, H)
    assert [r.category for r in host.log] == ["logCalls"]


ME_ONLY = ["fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2GetContinuousStates",
           "fmi2GetNominalsOfContinuousStates", "fmi2GetEventIndicators", "fmi2EnterEventMode",
           "fmi2EnterContinuousTimeMode", "fmi2NewDiscreteStates", "fmi2CompletedIntegratorStep"]


def _api(cls, unzipped, md):
    """fmpy's typed wrappers of one interface's functions, for calling them with
    an instance of the other interface (same shared library, so same code)."""
    return cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="ChaplyginSleigh",
               instanceName="api")


def test_model_exchange_functions_on_a_cs_instance(new, undisturbed, unzipped, model_description):
    host = new()
    c = host.c
    me = _api(FMU2Model, unzipped, model_description)
    x = (fmi2Real * 7)()
    b1, b2 = fmi2Boolean(), fmi2Boolean()
    info = fmi2EventInfo()
    calls = {"fmi2SetTime": lambda: me.fmi2SetTime(c, 1.0),
             "fmi2SetContinuousStates": lambda: me.fmi2SetContinuousStates(c, x, 7),
             "fmi2GetDerivatives": lambda: me.fmi2GetDerivatives(c, x, 7),
             "fmi2GetContinuousStates": lambda: me.fmi2GetContinuousStates(c, x, 7),
             "fmi2GetNominalsOfContinuousStates": lambda: me.fmi2GetNominalsOfContinuousStates(c, x, 7),
             "fmi2GetEventIndicators": lambda: me.fmi2GetEventIndicators(c, None, 0),
             "fmi2EnterEventMode": lambda: me.fmi2EnterEventMode(c),
             "fmi2EnterContinuousTimeMode": lambda: me.fmi2EnterContinuousTimeMode(c),
             "fmi2NewDiscreteStates": lambda: me.fmi2NewDiscreteStates(c, byref(info)),
             "fmi2CompletedIntegratorStep": lambda: me.fmi2CompletedIntegratorStep(c, 1, byref(b1), byref(b2))}
    assert sorted(calls) == sorted(ME_ONLY)
    try:
        for name, call in calls.items():
            expect(host, f"{name} on a co-simulation instance", call, ERROR,
                   f"{name}: only for model exchange")
    finally:
        me.freeLibrary()
    assert list(x) == [0.0] * 7
    t, _ = steps(host, 0.0)
    assert steps(host, t)[1] == undisturbed


def test_co_simulation_functions_on_a_me_instance(new, unzipped, model_description):
    host = new("ME")
    c = host.c
    cs = _api(FMU2Slave, unzipped, model_description)
    vr, order, value = (fmi2ValueReference * 1)(1), (fmi2Integer * 1)(1), (fmi2Real * 1)()
    tau = (fmi2ValueReference * 1)(0)
    calls = {"fmi2DoStep": lambda: cs.fmi2DoStep(c, 0.0, 0.1, 1),
             "fmi2SetRealInputDerivatives": lambda: cs.fmi2SetRealInputDerivatives(c, tau, 1, order, value),
             "fmi2GetRealOutputDerivatives": lambda: cs.fmi2GetRealOutputDerivatives(c, vr, 1, order, value)}
    try:
        for phase in ("event mode", "terminated"):
            for name, call in calls.items():
                expect(host, f"{name} on a model-exchange instance ({phase})", call, ERROR,
                       f"{name}: only for co-simulation")
            if phase == "event mode":
                host.fmu.terminate()
    finally:
        cs.freeLibrary()
    assert list(value) == [0.0]


def test_model_exchange_calls_out_of_order(new):
    host = new("ME")
    f = host.fmu
    x = np.array([0.3, -0.7, 0.4, 1.0, 2.0, 0.1, 0.9])
    cx = np.ctypeslib.as_ctypes(x.copy())
    expect(host, "fmi2SetContinuousStates in event mode", lambda: f.setContinuousStates(cx, 7), ERROR,
           "fmi2SetContinuousStates: not allowed in event mode")
    expect(host, "fmi2CompletedIntegratorStep in event mode", f.completedIntegratorStep, ERROR,
           "not allowed in event mode")
    f.enterContinuousTimeMode()
    expect(host, "fmi2EnterContinuousTimeMode twice", f.enterContinuousTimeMode, ERROR,
           "fmi2EnterContinuousTimeMode: not allowed in continuous-time mode")
    expect(host, "fmi2NewDiscreteStates in continuous-time mode", f.newDiscreteStates, ERROR,
           "not allowed in continuous-time mode")
    f.setContinuousStates(cx, 7)
    for n in (6, 8, 0):
        buf = np.ctypeslib.as_ctypes(np.zeros(8))
        expect(host, f"fmi2SetContinuousStates nx = {n}", lambda: f.setContinuousStates(buf, n), ERROR,
               f"{n} states given, the model has 7")
        expect(host, f"fmi2GetDerivatives nx = {n}", lambda: f.getDerivatives(buf, n), ERROR,
               f"{n} states given, the model has 7")
    expect(host, "fmi2GetEventIndicators ni = 1",
           lambda: f.getEventIndicators(np.ctypeslib.as_ctypes(np.zeros(1)), 1), ERROR,
           "1 event indicators, the model has none")
    expect(host, "fmi2SetTime nan", lambda: f.setTime(math.nan), ERROR, "time nan is not finite")
    bad = x.copy()
    bad[5] = math.inf
    expect(host, "fmi2SetContinuousStates with phi = inf",
           lambda: f.setContinuousStates(np.ctypeslib.as_ctypes(bad), 7), ERROR,
           "phi = inf is not finite; nothing was set")
    assert np.array_equal(host.states(), x)
    f.terminate()
    expect(host, "fmi2SetTime after fmi2Terminate", lambda: f.setTime(1.0), ERROR, "not allowed in terminated")


# ------------------------------------------------------------- fmi2DoStep

def test_bad_do_step_arguments_are_refused(new, undisturbed):
    host = new()
    t, _ = steps(host, 0.0)          # t = 0.5
    for h in (0.0, -0.1, -0.0, math.nan, math.inf, -math.inf):
        expect(host, f"fmi2DoStep communicationStepSize {h}", lambda: host.fmu.doStep(t, h), ERROR,
               f"communicationStepSize {h:g} must be finite and > 0")
    for point in (0.0, 0.4, 0.6, 0.5 + 1e-6, math.nan, math.inf):
        expect(host, f"fmi2DoStep currentCommunicationPoint {point} (FMU at 0.5)",
               lambda: host.fmu.doStep(point, H), ERROR,
               "currentCommunicationPoint", "is not the FMU's time 0.5")
    assert host.fmu.getStatus(0) == OK and host.fmu.getRealStatus(2) == t
    assert steps(host, t)[1] == undisturbed


def test_step_below_the_time_resolution_is_refused(new):
    host = new(start_time=1e6)
    expect(host, "fmi2DoStep step 1e-12 at t = 1e6", lambda: host.fmu.doStep(1e6, 1e-12), ERROR,
           "communicationStepSize 1e-12 is below the time resolution at t = 1e+06")
    host.fmu.doStep(1e6, 0.1)


def test_communication_point_within_rounding_is_accepted(new):
    """Hosts that compute t0 + n h instead of accumulating differ by rounding
    only; such a point is accepted (and adopted)."""
    host = new()
    t = 0.0
    for _ in range(3):
        host.fmu.doStep(t, H)
        t += H                       # 0.30000000000000004
    host.fmu.doStep(3 * 0.1 - 1e-15, H)
    assert host.fmu.getRealStatus(2) == 3 * 0.1 - 1e-15 + H


# ---------------------------------------------------------- integrator failure

def _last_good_time(message):
    return float(re.search(r"last good time t = (\S+) ", message).group(1))


FAILURES = {
    # name: (start values, tau, start time, step, message words, progress expected)
    "too many steps (forcing_amplitude 1e300)": (
        {"forcing_amplitude": 1e300}, 0.0, 0.0, 1.0, "too many integrator steps in one call", True),
    "non-finite (forcing_amplitude 1e308, b 0)": (
        {"forcing_amplitude": 1e308, "b": 0.0}, 0.0, 0.0, 1.0, "the derivatives became non-finite", True),
    "step size underflow (forcing_amplitude 1e8 at t = 1e7)": (
        {"forcing_amplitude": 1e8}, 0.0, 1e7, 1.0, "step size underflow", True),
    "non-finite at the start (tau 1e308)": (
        {}, 1e308, 0.0, 1.0, "the derivatives became non-finite", False),
}


@pytest.mark.parametrize("case", list(FAILURES))
def test_integrator_failure_is_a_discard_at_the_last_good_time(new, case):
    start, tau, t0, h, words, progress = FAILURES[case]
    host = new(start=start, start_time=t0)
    host.fmu.setReal([VR["tau"]], [tau])
    message = expect(host, f"fmi2DoStep {case}", lambda: host.fmu.doStep(t0, h), DISCARD, words,
                     "the state is kept at the last good time",
                     f"(step was {t0:.17g} to {t0 + h:.17g})")
    last = host.fmu.getRealStatus(2)      # fmi2LastSuccessfulTime
    assert _last_good_time(message) == last
    if progress:
        assert t0 < last < t0 + h
    else:
        assert last == t0
    assert host.fmu.getStatus(0) == DISCARD  # fmi2DoStepStatus
    states = host.states()
    assert np.all(np.isfinite(states))
    # all outputs can be read (derivatives there may be the non-finite ones)
    assert len(host.fmu.getReal(OUTPUTS)) == len(OUTPUTS)
    if not progress:
        assert np.all(states == 0.0)
    if start.get("b") == 0.0:
        # b = 0, u = 0: omega, theta, phi, phi_dot are known in closed form at `last`
        alpha, i_r, a = 1.5, 0.5, start["forcing_amplitude"]
        c, s = 1 - math.cos(last), last - math.sin(last)
        expected = [0.0, a * c / alpha, a * s / alpha, 0.0, 0.0, -a * s / i_r, -a * c / i_r]
        assert np.allclose(states, expected, rtol=1e-6, atol=0)
    # after a discard only getters, terminate and reset are allowed
    expect(host, f"fmi2DoStep after the discard ({case})", lambda: host.fmu.doStep(last, h), ERROR,
           "fmi2DoStep: not allowed in step failed")
    expect(host, f"fmi2SetReal tau after the discard ({case})",
           lambda: host.fmu.setReal([VR["tau"]], [0.0]), ERROR,
           "tau: an input cannot be set after a discarded step or fmi2Terminate in step failed")
    host.fmu.terminate()
    initialize_with(host, {"forcing_amplitude": 2.0}, reset=True)
    fresh = new()
    assert steps(host, 0.0, 10)[1] == steps(fresh, 0.0, 10)[1]


# ------------------------------------------------------------ fmi2Instantiate

def test_bad_instantiate_returns_null(unzipped, model_description):
    lib = FMU2Slave(guid=model_description.guid, unzipDirectory=unzipped,
                    modelIdentifier="ChaplyginSleigh", instanceName="probe")
    log = []
    good = recording_callbacks(log)
    no_alloc = fmi2CallbackFunctions()
    no_alloc.logger = good.logger
    no_alloc.freeMemory = good.freeMemory
    guid = model_description.guid.encode()
    resources = b"file:///nonexistent"
    cases = [
        ("wrong GUID", (b"a", 1, b"{00000000-0000-0000-0000-000000000000}", resources, byref(good)),
         'GUID "{00000000-0000-0000-0000-000000000000}" does not match this FMU\'s ' + model_description.guid),
        ("NULL GUID", (b"a", 1, None, resources, byref(good)), 'GUID "(null)" does not match'),
        ("empty instanceName", (b"", 1, guid, resources, byref(good)), "instanceName is empty"),
        ("NULL instanceName", (None, 0, guid, resources, byref(good)), "instanceName is empty"),
        ("fmuType 2", (b"a", 2, guid, resources, byref(good)), "unknown fmuType 2"),
        ("fmuType -1", (b"a", -1, guid, resources, byref(good)), "unknown fmuType -1"),
        ("NULL callbacks", (b"a", 1, guid, resources, None), None),
        ("callbacks without allocateMemory", (b"a", 1, guid, resources, byref(no_alloc)), None),
    ]
    try:
        for case, args, words in cases:
            log.clear()
            assert lib.fmi2Instantiate(*args, 0, 0) is None, case
            if words is None:
                assert log == [], case
                print(f"ROBUSTNESS | fmi2Instantiate {case} | NULL | (none) | (no logger to use)")
                continue
            [(status, category, message)] = log
            assert status == ERROR and category == "logStatusError" and words in message, (case, message)
            print(f"ROBUSTNESS | fmi2Instantiate {case} | NULL | {category} | {message}")
        # the library is still fine: a correct instantiation works
        for kind in (0, 1):
            c = lib.fmi2Instantiate(b"ok", kind, guid, resources, byref(good), 0, 0)
            assert c is not None
            lib.fmi2FreeInstance(c)
        assert log == []
    finally:
        lib.freeLibrary()
