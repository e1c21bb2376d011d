"""Regression tests for what testing the FMU in importers found (state handles, phases, units, messages),
each reproducing the original failure first (run against the build before
the fix, every one of them failed as its docstring says):

1. a state handle that is not one of the instance's live states (the state
   itself where its address is expected, a freed one, another instance's,
   foreign memory) crashed the FMU or was used: now refused, every FMU-state
   function, fmi2Error/fmi3Error with one message, nothing written;
2. (tests/test_fmi3.py: FMI 3.0 discard keeps the state, step mode goes on);
3. fmi2DeSerializeFMUstate accepted a co-simulation state whose phase was a
   model-exchange one (checksum recomputed);
4. units written directly on the variables: now on declared types;
5. messages printed enum numbers, and long messages were cut at 512 (FMI
   2.0) or 600 (FMI 3.0) bytes: now names, and one buffer size that cuts
   visibly and alike.
"""
from __future__ import annotations

import json
import os
import re
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import fmi2String
from fmpy.fmi3 import fmi3String
from lxml import etree

from helpers.fmi3_host import make_host3
from helpers.fmu_host import ERROR, make_host, status_of
from helpers.paths import ROOT
from helpers.state_format import fnv1a

TESTS = Path(__file__).resolve().parent
XML2 = ROOT / "fmu" / "modelDescription.xml"
XML3 = ROOT / "fmu" / "fmi3" / "modelDescription.xml"


def _row(case: str, version: str, status: int, message: str) -> None:
    print(f"ROBUSTNESS | {case} | {status} | logStatusError | {message}")


# ---------------------------------------------------------------- item 1

def _probe(version, unzipped_dir, guid):
    run = subprocess.run([sys.executable, "-m", "helpers.state_handle_probe", version,
                          unzipped_dir, guid], cwd=TESTS, capture_output=True, text=True,
                         timeout=120, env=os.environ.copy())
    # Before the fix: the child died of SIGSEGV in fmi2FreeFMUstate
    # (returncode -11) on the first call.
    assert run.returncode == 0, (run.returncode, run.stdout[-3000:], run.stderr[-3000:])
    lines = [json.loads(line) for line in run.stdout.splitlines() if line.startswith("{")]
    return lines[:-1], lines[-1]["usable"]


def _undisturbed_states(version, unzipped, md, unzipped3_, md3_):
    if version == "2":
        h = make_host(unzipped, md, start={"forcing_amplitude": 2.0})
        for k in range(15):
            h.fmu.doStep(k * 0.1, 0.1)
        out = list(h.states())
        h.free()
    else:
        h = make_host3(unzipped3_, md3_, start={"forcing_amplitude": 2.0})
        for k in range(15):
            h.fmu.doStep(k * 0.1, 0.1)
        out = list(h.states())
        h.fmu.freeInstance()
    return out


@pytest.mark.parametrize("version", ["2", "3"])
def test_state_handles_that_are_not_live_are_refused(version, unzipped, model_description,
                                                     unzipped3, md3):  # noqa: F811
    directory, md = (unzipped, model_description) if version == "2" else (unzipped3, md3)
    calls, usable = _probe(version, directory, md.guid)
    functions = {c["function"] for c in calls}
    assert len(functions) == 6  # get (into existing), set, free, size, serialize, deserialize
    assert {c["case"] for c in calls} == {"the state itself instead of its address", "freed",
                                          "another instance's",
                                          "foreign memory starting with the magic"}
    for c in calls:
        assert c["status"] == ERROR, c
        [message] = c["log"]
        assert c["function"] in message and "not a state of this FMU instance" in message, c
        if c["case"] != "another instance's" or c["function"].endswith("GetFMUstate"):
            _row(f'{c["function"]} with {c["case"]} handle', version, c["status"],
                 message)
    # the instance goes on exactly as one that never saw those calls
    assert usable == _undisturbed_states(version, unzipped, model_description, unzipped3, md3)


# ---------------------------------------------------------------- item 3

HEADER = struct.Struct("<4sIIII")
PHASES = {"instantiated": 1, "initialization mode": 2, "step": 4, "step failed": 8,
          "event mode": 16, "continuous-time mode": 32, "terminated": 64}


def _with_phase(blob: bytes, phase: int) -> bytes:
    data = blob[:16] + struct.pack("<I", phase) + blob[20:-8]
    return data + struct.pack("<Q", fnv1a(data))


WRONG_PHASES = {"CS": ["event mode", "continuous-time mode"], "ME": ["step", "step failed"]}


@pytest.mark.parametrize("kind", ["CS", "ME"])
def test_fmi2_deserialize_refuses_a_phase_of_the_other_interface(kind, unzipped, model_description):
    """Before the fix: a co-simulation state in continuous-time mode was
    accepted, after which fmi2DoStep and fmi2EnterEventMode were refused."""
    host = make_host(unzipped, model_description, kind)
    try:
        state = host.fmu.getFMUstate()
        blob = bytes(host.fmu.serializeFMUstate(state))
        host.fmu.freeFMUstate(state)
        for name in WRONG_PHASES[kind]:
            host.clear_log()
            bad = _with_phase(blob, PHASES[name])
            assert status_of(lambda: host.fmu.deSerializeFMUstate(bad)) == ERROR, name
            [record] = host.log
            interface = "co-simulation" if kind == "CS" else "model-exchange"
            assert f"a state in {name}" in record.message and interface in record.message
            assert not re.search(r"\(\d+\)", record.message)  # item 5: names, not numbers
            _row(f"fmi2DeSerializeFMUstate of a {kind} state with phase {name}", "2",
                 record.status, record.message)
        # every phase of the instance's own interface is still accepted
        good = {"CS": ["instantiated", "initialization mode", "step", "step failed", "terminated"],
                "ME": ["instantiated", "initialization mode", "event mode", "continuous-time mode",
                       "terminated"]}[kind]
        for name in good:
            s = host.fmu.deSerializeFMUstate(_with_phase(blob, PHASES[name]))
            host.fmu.freeFMUstate(s)
    finally:
        host.free()


def test_fmi3_deserialize_refuses_a_phase_of_the_other_interface(unzipped3, md3):  # noqa: F811
    h = make_host3(unzipped3, md3)
    try:
        blob = bytes(h.fmu.serializeFMUState(h.fmu.getFMUState()))
        for name in ["event mode", "continuous-time mode", "step failed"]:
            h.log.clear()
            with pytest.raises(Exception):
                h.fmu.deserializeFMUState(_with_phase(blob, PHASES[name]))
            [message] = h.errors()
            assert "is not a state of a co-simulation instance" in message
    finally:
        h.fmu.freeInstance()


# ---------------------------------------------------------------- item 4

# The unit of every variable that has one (the physics of the README).
UNITS = {"tau": "N.m", "u": "m/s", "omega": "rad/s", "theta": "rad", "x": "m", "y": "m",
         "phi": "rad", "phi_dot": "rad/s", "der(u)": "m/s2", "der(omega)": "rad/s2",
         "der(theta)": "rad/s", "der(x)": "m/s", "der(y)": "m/s", "der(phi)": "rad/s",
         "der(phi_dot)": "rad/s2", "kinetic_energy": "J", "constraint_force": "N", "m": "kg",
         "I": "kg.m2", "I_r": "kg.m2", "b": "m", "c": "N.s/m", "forcing_amplitude": "N.m",
         "forcing_frequency": "rad/s", "forcing_phase": "rad", "rel_tol": "1", "abs_tol": "1",
         "time": "s", "sensitivities": "1", "du_du0": "1", "du_domega0": "m",
         "domega_du0": "1/m", "domega_domega0": "1"}


def _typed_units(xml: Path):
    """name -> (unit attribute on the variable, unit of its declared type)."""
    root = etree.parse(str(xml)).getroot()
    if root.get("fmiVersion") == "2.0":
        types = {t.get("name"): t[0].get("unit") for t in root.iter("SimpleType")}
        rows = [(v.get("name"), v[0]) for v in root.iter("ScalarVariable")]
    else:
        types = {t.get("name"): t.get("unit") for t in root.iter("Float64Type")}
        rows = [(v.get("name"), v) for v in root.find("ModelVariables")]
    return {name: (e.get("unit"), types.get(e.get("declaredType"))) for name, e in rows}


@pytest.mark.parametrize("xml", [XML2, XML3], ids=["fmi2", "fmi3"])
def test_units_come_from_declared_types(xml):
    """Before the fix: unit= on every variable, no declared type (importers
    that read units from <TypeDefinitions> only found none)."""
    units = _typed_units(xml)
    expected = {k: v for k, v in UNITS.items() if k != "time" or "fmi3" in str(xml)}
    assert set(units) == set(expected)
    for name, unit in expected.items():
        direct, declared = units[name]
        assert direct is None, (name, direct)
        assert declared == unit, (name, declared, unit)


@pytest.mark.parametrize("path", ["fmu_path", "fmu3_path"])
def test_fmpy_reads_the_units_through_the_declared_types(path, request):
    md = read_model_description(str(request.getfixturevalue(path)))
    for v in md.modelVariables:
        assert v.declaredType is not None and v.declaredType.unit == UNITS[v.name], v.name


# ---------------------------------------------------------------- item 5

def test_deserialize_names_interfaces_not_numbers(unzipped, model_description):
    """Before the fix: "state of another FMU type (0)"."""
    me, cs = make_host(unzipped, model_description, "ME"), make_host(unzipped, model_description)
    try:
        state = me.fmu.getFMUstate()
        blob = me.fmu.serializeFMUstate(state)
        me.fmu.freeFMUstate(state)
        cs.clear_log()
        assert status_of(lambda: cs.fmu.deSerializeFMUstate(blob)) == ERROR
        [record] = cs.log
        assert "a model-exchange state given to a co-simulation instance" in record.message
        assert not re.search(r"\(\d+\)", record.message)
    finally:
        me.free()
        cs.free()


def _long_category_messages(n, unzipped, model_description, unzipped3, md3):
    """fmi2/fmi3SetDebugLogging with an unknown category of n characters."""
    name = ("x" * (n - 3) + "END").encode()
    h2 = make_host(unzipped, model_description)
    h3 = make_host3(unzipped3, md3)
    try:
        h2.clear_log()
        assert status_of(lambda: h2.fmu.fmi2SetDebugLogging(h2.c, 1, 1, (fmi2String * 1)(name))) == ERROR
        h3.log.clear()
        assert status_of(lambda: h3.fmu.fmi3SetDebugLogging(h3.c, True, 1,
                                                            (fmi3String * 1)(name))) == ERROR
        [m2] = [r.message for r in h2.log]
        [m3] = h3.errors()
        prefix = h3.fmu.instanceName + ": "
        assert m3.startswith(prefix)
        return m2, m3[len(prefix):]
    finally:
        h2.free()
        h3.fmu.freeInstance()


def test_a_600_character_message_is_whole_in_both_versions(unzipped, model_description,
                                                          unzipped3, md3):  # noqa: F811
    """Before the fix: cut at 511 bytes (FMI 2.0) and at 200 characters of
    the name (FMI 3.0)."""
    m2, m3 = _long_category_messages(600, unzipped, model_description, unzipped3, md3)
    assert m2.endswith('END"') and m3.endswith('END"')
    assert m2.replace("fmi2", "fmi3") == m3


def test_a_message_too_long_is_cut_alike_and_visibly(unzipped, model_description,
                                                    unzipped3, md3):  # noqa: F811
    m2, m3 = _long_category_messages(3000, unzipped, model_description, unzipped3, md3)
    assert m2.endswith(" [...]") and m3.endswith(" [...]")
    assert len(m2) == len(m3) == 1023  # one buffer of 1024 bytes for every message
    assert m2.replace("fmi2", "fmi3") == m3


# ------------------------------------------- the sources alone build the FMU

def _built_from_sources(unzipped_dir: str, v3: bool, tmp_path: Path) -> Path:
    """A copy of the unpacked FMU whose binary is compiled from its sources/
    alone, as listed in the FMU (FMI 2.0 <SourceFiles>, FMI 3.0
    sources/buildDescription.xml), the FMI headers from fmpy."""
    import shutil

    import fmpy

    src = Path(unzipped_dir) / "sources"
    if v3:
        names = [f.get("name") for f in etree.parse(str(src / "buildDescription.xml")).iter("SourceFile")]
    else:
        root = etree.parse(str(Path(unzipped_dir) / "modelDescription.xml")).getroot()
        names = sorted({f.get("name") for f in root.iter("File")})
    copy = tmp_path / ("fmu3" if v3 else "fmu2")
    shutil.copytree(unzipped_dir, copy)
    platform = "x86_64-linux" if v3 else "linux64"
    binary = copy / "binaries" / platform / "ChaplyginSleigh.so"
    binary.unlink()
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([os.environ.get("CC", "cc"), "-std=c99", "-O2", "-shared", "-fPIC",
                    f"-I{headers}", f"-I{copy / 'sources'}",
                    *[str(copy / "sources" / n) for n in names], "-o", str(binary),
                    "-Wl,--no-undefined", "-lm"], check=True)
    return copy


@pytest.mark.skipif(bool(os.environ.get("SLEIGH_SANITIZED")),
                    reason="an unsanitized build inside the sanitizer run")
@pytest.mark.parametrize("v3", [False, True], ids=["fmi2", "fmi3"])
def test_the_packed_sources_alone_build_a_working_fmu(v3, unzipped, unzipped3, tmp_path):  # noqa: F811
    from fmpy import simulate_fmu

    built = _built_from_sources(unzipped3 if v3 else unzipped, v3, tmp_path)
    kwargs = dict(fmi_type="CoSimulation", stop_time=5.0, output_interval=0.1,
                  start_values={"forcing_amplitude": 2.0}, output=["u", "omega", "x", "y"])
    ours = simulate_fmu(str(built), **kwargs)
    shipped = simulate_fmu(unzipped3 if v3 else unzipped, **kwargs)
    for name in kwargs["output"]:
        assert np.max(np.abs(ours[name] - shipped[name])) <= 1e-12, name
