"""The FMI 3.0 FMU (dist/ChaplyginSleigh-fmi3.fmu): valid for fmpy and the
FMI 3.0 schemas, the same variables as the FMI 2.0 FMU, the same results
(to 1e-12; in practice bit for bit) in co-simulation and model exchange,
FMU state and serialisation, directional and adjoint derivatives, and a
logged fmi3Error from every function it does not support."""
from __future__ import annotations

import ctypes
import re
from ctypes import byref, c_bool, c_double, c_int32, c_size_t, c_uint32, c_void_p
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import fmi3LogMessageCallback
from lxml import etree

from helpers.fmi3_host import DISCARD, ERROR, OK, make_host3, robustness, run_cs3
from helpers.fmu_host import STATE_VRS, STATES, VR, make_host, run_cs
from helpers.paths import ROOT

XML3 = ROOT / "fmu" / "fmi3" / "modelDescription.xml"
BUILD3 = ROOT / "fmu" / "fmi3" / "buildDescription.xml"
TIME_VR = int(etree.parse(str(XML3)).getroot().find("ModelVariables")
              .find("Float64[@name='time']").get("valueReference"))
TOL = 1e-12



# ------------------------------------------------------------ the description

def test_fmpy_validate_finds_no_problem(fmu3_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu3_path)) == []


@pytest.mark.parametrize("xsd, xml", [("fmi3ModelDescription.xsd", XML3),
                                      ("fmi3BuildDescription.xsd", BUILD3)])
def test_xml_validates_against_fmi3_schema(xsd, xml):
    schema_dir = Path(fmpy.__file__).parent / "schema" / "fmi3"
    schema = etree.XMLSchema(etree.parse(str(schema_dir / xsd)))
    assert schema.validate(etree.parse(str(xml))), schema.error_log


def test_packed_files(unzipped3):
    root = Path(unzipped3)
    assert (root / "modelDescription.xml").read_bytes() == XML3.read_bytes()
    assert (root / "binaries" / "x86_64-linux" / "ChaplyginSleigh.so").is_file()
    built = etree.parse(str(BUILD3))
    for f in built.iter("SourceFile"):
        assert (root / "sources" / f.get("name")).is_file(), f.get("name")


def test_same_variables_as_the_fmi2_fmu(md3, model_description):
    v2 = {v.name: v for v in model_description.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables}
    assert md3.guid == model_description.guid
    assert set(v3) - set(v2) == {"time"}
    assert v3["time"].valueReference == TIME_VR and v3["time"].causality == "independent"
    for name, a in v2.items():
        b = v3[name]
        assert b.type == "Float64", name
        for attr in ("valueReference", "causality", "variability", "initial", "start", "unit",
                     "min"):
            assert getattr(a, attr) == getattr(b, attr), (name, attr)
        if a.derivative is not None:
            assert b.derivative is not None and b.derivative.name == a.derivative.name, name


def test_same_model_structure_as_the_fmi2_fmu(md3, model_description):
    def deps(unknowns):
        return {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in unknowns}
    assert deps(md3.outputs) == deps(model_description.outputs)
    assert deps(md3.derivatives) == deps(model_description.derivatives)
    assert deps(md3.initialUnknowns) == deps(model_description.initialUnknowns)


def test_every_fmi3_function_is_exported(unzipped3):
    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text()
    names = sorted(set(re.findall(r"#define (fmi3\w+)\s+fmi3FullName", header)))
    assert len(names) > 70
    import ctypes
    lib = ctypes.CDLL(str(Path(unzipped3) / "binaries" / "x86_64-linux" / "ChaplyginSleigh.so"))
    missing = [n for n in names if not hasattr(lib, n)]
    assert missing == []


# ------------------------------------------------------------ co-simulation

@pytest.mark.parametrize("step", [0.1, 1.0])
def test_cs_builtin_forcing_matches_fmi2(unzipped, model_description, unzipped3, md3, step):
    start = {"forcing_amplitude": 2.0, "forcing_frequency": 1.0}
    h2 = make_host(unzipped, model_description, start=start)
    h3 = make_host3(unzipped3, md3, start=start)
    try:
        _, s2 = run_cs(h2, 50.0, step)
        _, s3 = run_cs3(h3, 50.0, step)
        assert h3.fmu.getFloat64([TIME_VR])[0] == pytest.approx(50.0, abs=1e-9)
    finally:
        h2.free()
        h3.fmu.freeInstance()
    assert np.max(np.abs(s3 - s2)) <= TOL


def test_cs_external_torque_matches_fmi2(unzipped, model_description, unzipped3, md3):
    """A zero-order hold input (no input derivatives: FMI 3.0 has none), a
    non-default start time and parameters, and all the outputs."""
    start = {"m": 1.3, "I": 0.7, "I_r": 0.4, "b": 0.8, "c": 0.3, "forcing_amplitude": 0.5,
             "forcing_frequency": 1.7, "forcing_phase": 0.3, "u": 0.2, "omega": -0.1}
    tau = lambda t: -1.1 * np.sin(t) + 0.05 * t
    outputs = [VR[n] for n in STATES + ["kinetic_energy", "constraint_force", "der(omega)"]]
    h2 = make_host(unzipped, model_description, start=start, start_time=3.0)
    h3 = make_host3(unzipped3, md3, start=start, start_time=3.0)
    try:
        for k in range(200):
            t = 3.0 + 0.05 * k
            h2.fmu.setReal([VR["tau"]], [tau(t)])
            h3.fmu.setFloat64([VR["tau"]], [tau(t)])
            h2.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.05)
            h3.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.05)
            a = np.array(h2.fmu.getReal(outputs))
            b = np.array(h3.fmu.getFloat64(outputs))
            assert np.max(np.abs(a - b)) <= TOL, k
        d2 = h2.fmu.getRealOutputDerivatives([VR["u"], VR["kinetic_energy"]], [1, 1])
        d3 = h3.fmu.getOutputDerivatives([VR["u"], VR["kinetic_energy"]], [1, 1])
        assert np.max(np.abs(np.array(d2) - np.array(d3))) <= TOL
    finally:
        h2.free()
        h3.fmu.freeInstance()


def test_simulate_fmu_cs_matches_fmi2(fmu_path, fmu3_path):
    kw = dict(fmi_type="CoSimulation", start_values={"forcing_amplitude": 2.0}, stop_time=20.0,
              output_interval=0.1, output=STATES)
    r2 = fmpy.simulate_fmu(str(fmu_path), **kw)
    r3 = fmpy.simulate_fmu(str(fmu3_path), **kw)
    assert len(r2) == len(r3)
    for name in STATES:
        assert np.max(np.abs(r2[name] - r3[name])) <= TOL, name


# ------------------------------------------------------------ model exchange

def test_simulate_fmu_me_matches_fmi2(fmu_path, fmu3_path):
    kw = dict(fmi_type="ModelExchange", start_values={"forcing_amplitude": 2.0}, stop_time=20.0,
              output_interval=0.1, output=STATES, relative_tolerance=1e-8)
    r2 = fmpy.simulate_fmu(str(fmu_path), **kw)
    r3 = fmpy.simulate_fmu(str(fmu3_path), **kw)
    assert len(r2) == len(r3)
    for name in STATES:
        assert np.max(np.abs(r2[name] - r3[name])) <= TOL, name


def test_me_derivatives_and_jacobians_match_fmi2(unzipped, model_description, unzipped3, md3):
    from ctypes import c_double as d
    start = {"forcing_amplitude": 2.0, "forcing_frequency": 1.3}
    h2 = make_host(unzipped, model_description, kind="ME", start=start)
    h2.fmu.enterContinuousTimeMode()
    h3 = make_host3(unzipped3, md3, kind="ME", start=start)
    rng = np.random.default_rng(3)
    knowns = [VR["tau"]] + STATE_VRS
    unknowns = [VR[f"der({s})"] for s in STATES] + [VR["kinetic_energy"], VR["constraint_force"]]
    assert h3.fmu.getNumberOfContinuousStates() == 7
    assert h3.fmu.getNumberOfEventIndicators() == 0
    try:
        for _ in range(20):
            t, x, tau = float(rng.uniform(0, 50)), rng.normal(size=7) * 3, float(rng.normal())
            for h, setr in ((h2, h2.fmu.setReal), (h3, h3.fmu.setFloat64)):
                h.fmu.setTime(t)
                h.fmu.setContinuousStates((d * 7)(*x), 7)
                setr([VR["tau"]], [tau])
            dx2, dx3 = (d * 7)(), (d * 7)()
            h2.fmu.getDerivatives(dx2, 7)
            h3.fmu.getContinuousStateDerivatives(dx3, 7)
            assert np.max(np.abs(np.array(dx2[:]) - np.array(dx3[:]))) <= TOL
            j2 = np.array([h2.fmu.getDirectionalDerivative(unknowns, [k], [1.0]) for k in knowns]).T
            j3 = np.array([h3.fmu.getDirectionalDerivative(unknowns, [k], [1.0]) for k in knowns]).T
            assert np.max(np.abs(j2 - j3)) <= TOL
            # The adjoint is the transpose: seed e_i over the unknowns gives row i.
            # (fmpy sizes the sensitivity by the unknowns: give it the knowns'.)
            a3 = np.array([h3.fmu.getAdjointDerivative(unknowns, knowns,
                                                      list(np.eye(len(unknowns))[i]),
                                                      nSensitivity=len(knowns))
                           for i in range(len(unknowns))])
            assert np.max(np.abs(a3 - j3)) <= TOL
            seed = rng.normal(size=len(knowns))
            combo = h3.fmu.getDirectionalDerivative(unknowns, knowns, list(seed))
            assert np.max(np.abs(np.array(combo) - j3 @ seed)) <= 1e-9
    finally:
        h2.free()
        h3.fmu.freeInstance()


# ------------------------------------------------------------ FMU state

def test_fmu_state_and_serialisation(unzipped3, md3):
    start = {"forcing_amplitude": 2.0}
    h = make_host3(unzipped3, md3, start=start)
    other = make_host3(unzipped3, md3, start=start)
    try:
        run_cs3(h, 10.0, 0.5)
        saved = h.fmu.getFMUState()
        blob = h.fmu.serializeFMUState(saved)
        _, first = run_cs3(h, 20.0, 0.5, start_time=10.0)
        h.fmu.setFMUState(saved)
        _, again = run_cs3(h, 20.0, 0.5, start_time=10.0)
        assert np.array_equal(first, again)
        # A serialised state continues bit for bit in another instance.
        restored = other.fmu.deserializeFMUState(blob)
        other.fmu.setFMUState(restored)
        _, elsewhere = run_cs3(other, 20.0, 0.5, start_time=10.0)
        assert np.array_equal(first, elsewhere)
        assert blob[:4] == b"CSL3"
        # Every single-byte corruption is refused with a message.
        for i in (0, 5, 9, 13, 17, 30, len(blob) - 1):
            bad = bytearray(blob)
            bad[i] ^= 0x40
            other.log.clear()
            with pytest.raises(FMICallException):
                other.fmu.deserializeFMUState(bytes(bad))
            assert other.errors() and "fmi3DeserializeFMUState" in other.errors()[-1]
        with pytest.raises(FMICallException):
            other.fmu.deserializeFMUState(blob[:-1])
        h.fmu.freeFMUState(saved)
        other.fmu.freeFMUState(restored)
    finally:
        h.fmu.freeInstance()
        other.fmu.freeInstance()


def test_me_state_is_refused_by_a_cs_instance(unzipped3, md3):
    me = make_host3(unzipped3, md3, kind="ME")
    cs = make_host3(unzipped3, md3)
    try:
        blob = me.fmu.serializeFMUState(me.fmu.getFMUState())
        with pytest.raises(FMICallException):
            cs.fmu.deserializeFMUState(blob)
        assert "a model-exchange state given to a co-simulation instance" in cs.errors()[-1]
    finally:
        me.fmu.freeInstance()
        cs.fmu.freeInstance()


# ------------------------------------------------------------ bad input

def test_bad_input_is_refused_and_changes_nothing(unzipped3, md3):
    h = make_host3(unzipped3, md3, start={"forcing_amplitude": 2.0})
    try:
        before = h.states()
        vr = (c_uint32 * 2)(VR["tau"], VR["u"])
        nan = (c_double * 2)(float("nan"), 1.0)
        S, D, B = c_size_t, c_double, c_bool
        out = (byref(B()), byref(B()), byref(B()), byref(D()))
        cases = [
            ("fmi3SetFloat64", "tau = NaN", (vr, S(1), nan, S(1)), "not finite"),
            ("fmi3SetFloat64", "nValues != nValueReferences", (vr, S(2), nan, S(1)), "nValues"),
            ("fmi3SetFloat64", "fixed parameter m after initialization",
             ((c_uint32 * 1)(VR["m"]), S(1), (D * 1)(2.0), S(1)), "fixed parameter"),
            ("fmi3SetFloat64", "the independent variable time",
             ((c_uint32 * 1)(TIME_VR), S(1), (D * 1)(2.0), S(1)), "independent"),
            ("fmi3GetFloat64", "unknown value reference 99",
             ((c_uint32 * 1)(99), S(1), (D * 1)(), S(1)), "value reference 99"),
            ("fmi3GetFloat64", "NULL valueReferences", (None, S(1), (D * 1)(), S(1)), "NULL"),
            ("fmi3DoStep", "communicationStepSize -1", (D(0.0), D(-1.0), B(True)) + out,
             "communicationStepSize"),
            ("fmi3DoStep", "communicationStepSize +inf", (D(0.0), D(float("inf")), B(True)) + out,
             "communicationStepSize"),
            ("fmi3DoStep", "currentCommunicationPoint not the FMU's time",
             (D(5.0), D(1.0), B(True)) + out, "not the FMU's time"),
            ("fmi3DoStep", "currentCommunicationPoint NaN", (D(float("nan")), D(1.0), B(True)) + out,
             "not the FMU's time"),
            ("fmi3DoStep", "NULL output arguments", (D(0.0), D(1.0), B(True), None, None, None, None),
             "NULL output"),
            ("fmi3GetContinuousStates", "on a co-simulation instance", ((D * 7)(), S(7)),
             "only for model exchange"),
            ("fmi3EnterInitializationMode", "in step mode",
             (B(False), D(0.0), D(0.0), B(False), D(0.0)), "not allowed"),
            ("fmi3GetOutputDerivatives", "order 3",
             ((c_uint32 * 1)(VR["u"]), S(1), (c_int32 * 1)(3), (D * 1)(), S(1)), "order 3"),
            ("fmi3GetDirectionalDerivative", "a parameter as known",
             ((c_uint32 * 1)(VR["u"]), S(1), (c_uint32 * 1)(VR["m"]), S(1), (D * 1)(1.0), S(1),
              (D * 1)(), S(1)), "not a continuous state"),
            ("fmi3GetDirectionalDerivative", "nSeed != nKnowns",
             ((c_uint32 * 1)(VR["u"]), S(1), (c_uint32 * 1)(VR["u"]), S(1), (D * 1)(1.0), S(2),
              (D * 1)(), S(1)), "nSeed"),
            ("fmi3GetFMUState", "NULL FMUState", (None,), "NULL"),
            ("fmi3SetFMUState", "NULL FMUState", (None,), "NULL"),
            ("fmi3SetFMUState", "a pointer that is not an FMU state", ((D * 8)(),),
             "not a state of this FMU"),
            ("fmi3DeserializeFMUState", "10 zero bytes",
             ((ctypes.c_uint8 * 10)(), S(10), byref(c_void_p())), "bytes"),
            ("fmi3SetDebugLogging", "unknown category",
             (B(True), S(1), (ctypes.c_char_p * 1)(b"nope")), "unknown log category"),
        ]
        for name, label, args, text in cases:
            h.log.clear()
            assert h.raw(name, *args) == ERROR, name
            assert len(h.errors()) == 1 and name in h.errors()[0] and text in h.errors()[0], \
                (name, h.log)
            robustness(f"{name} {label}", h.log[0])
        assert np.array_equal(h.states(), before)
        assert h.fmu.getFloat64([VR["tau"]]) == [0.0]
    finally:
        h.fmu.freeInstance()


def test_bad_parameters_are_refused_at_exit_initialization(unzipped3, md3):
    h = make_host3(unzipped3, md3, initialize=False)
    try:
        h.fmu.enterInitializationMode()
        h.fmu.setFloat64([VR["I_r"]], [0.0])
        with pytest.raises(FMICallException):
            h.fmu.exitInitializationMode()
        assert "I_r must be finite and > 0" in h.errors()[-1]
        robustness("fmi3ExitInitializationMode with I_r = 0", h.log[-1])
    finally:
        h.fmu.freeInstance()


# FMI 3.0, fmi3DoStep, on earlyReturn (docs/4_2_co-simulation_api.adoc of
# modelica/fmi-standard): "earlyReturn = fmi3True must not be used to signal
# that the requested step was not completed due to an error.  Instead, the
# function must return with an error code (fmi3Error or fmi3Fatal).
# Alternatively, the function can return with fmi3Discard, if the FMU is in
# the same state as before the call, i.e. the output argument values are
# undefined, but the computation may continue."  And fmi3Discard (2.2.3):
# "The call was not successful and the FMU is in the same state as before
# the call. [...] Advanced simulation algorithms can try alternative
# approaches to drive the simulation by calling the function with different
# arguments or calling another function."
#
# So after fmi3Discard the instance is exactly as before fmi3DoStep, in Step
# Mode: a retry with another step size is allowed (issue 11, item 2: it was
# refused "in step mode after a discarded step").  FMI 2.0 is unchanged (its
# step-failed state, tests/test_bad_input.py).

def _do_step3(h, t, step):
    ev, term, early, last = (c_bool(), c_bool(), c_bool(), c_double(-1.0))
    status = h.raw("fmi3DoStep", c_double(t), c_double(step), c_bool(True), byref(ev),
                   byref(term), byref(early), byref(last))
    return status, early.value, term.value, ev.value, last.value


def _everything(h):
    """Every Float64 the FMU has (time included), as bits."""
    vrs = [TIME_VR] + sorted(VR.values())
    return np.array(h.fmu.getFloat64(vrs)).tobytes()


def test_fmi3_discard_keeps_the_state_and_step_mode_goes_on(unzipped3, md3):
    """The issue's case: fmi3DoStep(0, 1e300) with forcing: too many steps."""
    start = {"forcing_amplitude": 2.0, "forcing_frequency": 1.0}
    h = make_host3(unzipped3, md3, start=start)
    fresh = make_host3(unzipped3, md3, start=start)
    try:
        before = _everything(h)
        status, early, term, ev, last = _do_step3(h, 0.0, 1e300)
        assert status == DISCARD
        assert not early and not term and not ev
        [message] = h.errors()
        assert "fmi3DoStep" in message and "too many integrator steps" in message
        assert "the same state as before the call" in message
        robustness("fmi3DoStep(0, 1e300) with forcing (too many steps)", h.log[-1])
        assert _everything(h) == before          # the same state as before the call
        assert last == 0.0                       # where the FMU is
        h.log.clear()
        # the computation may continue: a smaller step from the same point,
        # bit for bit what an instance that never failed computes
        for k in range(10):
            assert _do_step3(h, k * 0.1, 0.1)[0] == OK, h.log
            assert _do_step3(fresh, k * 0.1, 0.1)[0] == OK
        assert h.errors() == []
        assert _everything(h) == _everything(fresh)
        h.fmu.terminate()
    finally:
        h.fmu.freeInstance()
        fresh.fmu.freeInstance()


def test_fmi3_discard_on_overflowing_derivatives(unzipped3, md3):
    """Derivatives that overflow: fmi3Discard, nothing changed, a retry is
    allowed (and discarded again: the state itself is the problem), and a
    saved state rescues the instance."""
    h = make_host3(unzipped3, md3, start={"omega": 1e150, "forcing_amplitude": 1.0})
    try:
        before = _everything(h)
        status, early, term, _ev, last = _do_step3(h, 0.0, 1.0)
        assert status == DISCARD and not early and not term and last == 0.0
        assert len(h.errors()) == 1 and "fmi3DoStep" in h.errors()[0]
        robustness("fmi3DoStep derivatives overflow (omega = 1e150)", h.log[-1])
        assert _everything(h) == before
        h.log.clear()
        assert _do_step3(h, 0.0, 1e-3)[0] == DISCARD
        robustness("fmi3DoStep retried after the discard", h.log[-1])
        assert _everything(h) == before
        h.fmu.setFloat64([VR["tau"]], [0.5])     # inputs can still be set in step mode
        h.fmu.terminate()
    finally:
        h.fmu.freeInstance()


# ------------------------------------------------------------ unsupported

def _unsupported_calls():
    vr = (c_uint32 * 1)(VR["tau"])
    buf = (c_double * 1)()
    sizes = (c_size_t * 1)()
    u64 = (ctypes.c_uint64 * 1)()
    q = (ctypes.c_int * 1)()
    S, B, D = c_size_t, c_bool, c_double
    one = (vr, S(1))
    return [
        ("fmi3GetInt32", one + ((c_int32 * 1)(), S(1))),
        ("fmi3SetBoolean", one + ((c_bool * 1)(), S(1))),
        ("fmi3GetString", one + ((c_void_p * 1)(), S(1))),
        ("fmi3GetBinary", one + (sizes, (c_void_p * 1)(), S(1))),
        ("fmi3SetBinary", one + (sizes, (c_void_p * 1)(), S(1))),
        ("fmi3GetFloat32", one + ((ctypes.c_float * 1)(), S(1))),
        ("fmi3SetUInt64", one + (u64, S(1))),
        ("fmi3GetClock", one + ((c_bool * 1)(),)),
        ("fmi3SetClock", one + ((c_bool * 1)(),)),
        ("fmi3GetNumberOfVariableDependencies", (VR["u"], byref(S()))),
        ("fmi3GetVariableDependencies", (VR["u"], sizes, (c_uint32 * 1)(), sizes, q, S(1))),
        ("fmi3EnterConfigurationMode", ()),
        ("fmi3ExitConfigurationMode", ()),
        ("fmi3GetIntervalDecimal", one + (buf, q)),
        ("fmi3GetIntervalFraction", one + (u64, u64, q)),
        ("fmi3GetShiftDecimal", one + (buf,)),
        ("fmi3GetShiftFraction", one + (u64, u64)),
        ("fmi3SetIntervalDecimal", one + (buf,)),
        ("fmi3SetIntervalFraction", one + (u64, u64)),
        ("fmi3SetShiftDecimal", one + (buf,)),
        ("fmi3SetShiftFraction", one + (u64, u64)),
        ("fmi3EvaluateDiscreteStates", ()),
        ("fmi3EnterStepMode", ()),
        ("fmi3EnterEventMode", ()),
        ("fmi3UpdateDiscreteStates", tuple(byref(B()) for _ in range(5)) + (byref(D()),)),
        ("fmi3ActivateModelPartition", (0, D(0.0))),
    ]


@pytest.mark.parametrize("name, args", _unsupported_calls(), ids=lambda v: v if isinstance(v, str) else "")
def test_unsupported_functions_return_error_with_a_message(unzipped3, md3, name, args):
    h = make_host3(unzipped3, md3)
    try:
        assert h.raw(name, *args) == ERROR
        assert len(h.errors()) == 1 and name in h.errors()[0], h.log
        robustness(f"{name} (not supported)", h.log[0])
    finally:
        h.fmu.freeInstance()


def test_unsupported_instantiations_return_null_with_a_message(unzipped3, md3):
    lib = ctypes.CDLL(str(Path(unzipped3) / "binaries" / "x86_64-linux" / "ChaplyginSleigh.so"))
    for name in ("fmi3InstantiateScheduledExecution", "fmi3InstantiateCoSimulation",
                 "fmi3InstantiateModelExchange"):
        getattr(lib, name).restype = c_void_p
    lib.fmi3FreeInstance.argtypes = [c_void_p]
    records = []
    log = []
    cb = fmi3LogMessageCallback(lambda env, status, cat, msg: (
        records.append((int(status), cat.decode(), msg.decode())), log.append(msg.decode())))
    token = md3.guid.encode()
    B, S = c_bool, c_size_t

    def row(case, text):
        assert text in log[-1] and records[-1][0] == ERROR, log
        print(f"ROBUSTNESS | {case} | NULL | {records[-1][1]} | {records[-1][2]}")

    assert not lib.fmi3InstantiateScheduledExecution(b"x", token, b"", B(False), B(False), None,
                                                     cb, None, None, None)
    row("fmi3InstantiateScheduledExecution (not supported)", "not supported")
    assert not lib.fmi3InstantiateCoSimulation(b"x", token, b"", B(False), B(False), B(True),
                                               B(False), None, S(0), None, cb, None)
    row("fmi3InstantiateCoSimulation eventModeUsed = true", "eventModeUsed")
    assert not lib.fmi3InstantiateCoSimulation(b"x", token, b"", B(False), B(False), B(False),
                                               B(False), (c_uint32 * 1)(1), S(1), None, cb, None)
    row("fmi3InstantiateCoSimulation with required intermediate variables", "intermediate")
    assert not lib.fmi3InstantiateCoSimulation(b"x", b"{wrong}", b"", B(False), B(False),
                                               B(False), B(False), None, S(0), None, cb, None)
    row("fmi3InstantiateCoSimulation wrong instantiationToken", "instantiationToken")
    assert not lib.fmi3InstantiateModelExchange(b"", token, b"", B(False), B(False), None, cb)
    row("fmi3InstantiateModelExchange empty instanceName", "instanceName")
    assert not lib.fmi3InstantiateModelExchange(None, token, b"", B(False), B(False), None, cb)
    row("fmi3InstantiateModelExchange NULL instanceName", "instanceName")
    n = len(log)
    # A NULL logger is allowed: nothing is logged, nothing crashes.
    inst = lib.fmi3InstantiateModelExchange(b"y", token, b"", B(False), B(False), None, None)
    assert inst
    lib.fmi3EnterEventMode.argtypes = [c_void_p]
    assert lib.fmi3EnterEventMode(inst) == ERROR
    lib.fmi3FreeInstance(inst)
    assert not lib.fmi3InstantiateModelExchange(b"", token, b"", B(False), B(False), None, None)
    assert len(log) == n


@pytest.mark.skipif(not __import__("os").environ.get("SLEIGH_SANITIZED"),
                    reason="only under ./build.sh sanitize")
def test_the_sanitized_binaries_are_the_ones_under_test(unzipped, unzipped3):
    for so in (Path(unzipped) / "binaries" / "linux64" / "ChaplyginSleigh.so",
               Path(unzipped3) / "binaries" / "x86_64-linux" / "ChaplyginSleigh.so"):
        data = so.read_bytes()
        assert b"__asan_report" in data and b"__ubsan_handle" in data, so
