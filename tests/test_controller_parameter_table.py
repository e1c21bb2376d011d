"""The controller's one parameter table (fmu/src/controller/controller_parameters.h) against
both controller model descriptions, attribute by attribute; against what the C code does
with it (defaults, each rule probed on both sides of its boundary, the FMU refusing); and
Python's defaults and validation (harness/defaults.py, the scenario reader, and the plant's
SleighParameters against fmu/src/plant/sleigh_parameters.h) against the C tables."""
from __future__ import annotations

import math
import os
import subprocess
import sys

import pytest
from lxml import etree

from helpers.paths import C_CONTROLLER, C_INCLUDES, C_PLANT, ROOT
from helpers.scenario_texts import GOOD, replaced

CONTROLLER = ROOT / "fmu" / "controller"
XML2 = CONTROLLER / "fmi2" / "modelDescription.xml"
XML3 = CONTROLLER / "fmi3" / "modelDescription.xml"
FIELDS = ["vr", "name", "kind", "start", "type", "unit", "min", "max", "rule", "description",
          "c_default"]
#: What each rule of the table says of a value (the header's comment, independently).
RULES = {
    "FINITE": lambda x: math.isfinite(x),
    "POSITIVE": lambda x: math.isfinite(x) and x > 0.0,
    "NONNEGATIVE": lambda x: math.isfinite(x) and x >= 0.0,
    "FREQUENCY": lambda x: math.isfinite(x) and x >= 1e-6,
    "LIMIT": lambda x: not math.isnan(x) and x > 0.0,
    "LAW": lambda x: x in (0, 1, 2),
    "SEED": lambda x: 0 <= x <= 2**31 - 1,
    "SCHEDULE_COUNT": lambda x: x in range(17),
    "WAYPOINT_COUNT": lambda x: x in range(65),
}
RULE_TEXT = {"FINITE": "finite", "NONNEGATIVE": "finite and >= 0", "POSITIVE": "finite and > 0",
             "FREQUENCY": "finite and >= 1e-6 rad/s", "LIMIT": "> 0 (INF for none)",
             "LAW": "0 (none), 1 (integral) or 2 (PD)", "SEED": "an integer >= 0",
             "SCHEDULE_COUNT": "an integer 0 .. 16", "WAYPOINT_COUNT": "an integer 0 .. 64"}
#: The declared min and max of each rule (FMI's min is inclusive; 5e-324 is the smallest
#: positive double).
RULE_BOUNDS = {"FINITE": ("", ""), "NONNEGATIVE": ("0", ""), "POSITIVE": ("5e-324", ""),
               "FREQUENCY": ("1e-06", ""),
               "LIMIT": ("5e-324", ""), "LAW": ("0", "2"), "SEED": ("0", "2147483647"),
               "SCHEDULE_COUNT": ("0", "16"), "WAYPOINT_COUNT": ("0", "64")}
#: Checks beyond a parameter's own rule (controller_check_parameters, by hand): the probe
#: values they refuse although the rule accepts them.
EXTRA_CHECKS = {("communication_step", 5e-324): "communication_step must be 0 or at least "
                "1.5e-154 s",
                **{("waypoint_count", float(n)): "waypoint_count > 0 needs law 2 (PD)"
                   for n in (1, 2, 3)},   # the default law is 1 (integral)
}


def _compile_and_run(tmp_path_factory, source: str, *sources: str, include: str) -> str:
    cc = os.environ.get("CC", "cc")
    exe = tmp_path_factory.mktemp("table") / "print"
    # Every C folder too, as build.sh has it: the controller core includes sleigh_glibc.h.
    subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Werror", f"-I{include}", *C_INCLUDES,
                    str(ROOT / "tests" / "c" / source), *map(str, sources), "-o", str(exe), "-lm"],
                   check=True)
    return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    out = _compile_and_run(tmp_path_factory, "print_controller_parameters.c",
                           C_CONTROLLER / "controller_core.c", include=str(C_CONTROLLER))
    rows, probes, count = [], None, None
    for line in out.splitlines():
        parts = line.split("\t")
        if parts[0] == "array":
            continue
        if parts[0] == "probes":
            probes = [float(p) for p in parts[1:]]
        elif parts[0] == "count":
            count = tuple(int(p) for p in parts[1:])
        else:
            row = dict(zip(FIELDS, parts))
            row["checks"] = parts[len(FIELDS):]
            rows.append(row)
    assert count == (len(rows), sum(r["kind"] == "REAL" for r in rows),
                     sum(r["kind"] == "INTEGER" for r in rows))
    for row in rows:
        row["checks"] = dict(zip(probes, row["checks"]))
    return rows


@pytest.fixture(scope="module")
def arrays(tmp_path_factory):
    out = _compile_and_run(tmp_path_factory, "print_controller_parameters.c",
                           C_CONTROLLER / "controller_core.c", include=str(C_CONTROLLER))
    names = ["vr", "first", "length", "name", "type", "unit", "rule", "description"]
    rows = []
    for line in out.splitlines():
        if line.startswith("array\t"):
            parts = line.split("\t")[1:]
            row = dict(zip(names, parts))
            row["start"] = [float(v) for v in parts[len(names)::2]]
            row["c_default"] = [float(v) for v in parts[len(names) + 1::2]]
            rows.append(row)
    return rows


@pytest.fixture(scope="module")
def plant_table(tmp_path_factory):
    out = _compile_and_run(tmp_path_factory, "print_parameters.c", C_PLANT / "sleigh_model.c",
                           C_PLANT / "sleigh_math.c", include=str(C_PLANT))
    names = ["vr", "name", "start", "type", "unit", "min", "max", "causality", "variability",
             "rule", "description", "c_default"]
    return [dict(zip(names, line.split("|"))) for line in out.splitlines()
            if not line.startswith("count|")]


def _xml_parameters(xml, arrays=()) -> dict[str, dict]:
    """The scalar parameters (the elements of the array parameters left out: see
    test_xml_arrays_are_the_table)."""
    root = etree.parse(str(xml)).getroot()
    v3 = root.get("fmiVersion") == "3.0"
    if v3:
        units = {t.get("name"): t.get("unit") for t in root.iter("Float64Type")}
        elements = [(v, v, v.tag) for v in root.find("ModelVariables")
                    if v.get("causality") == "parameter"]
    else:
        units = {t.get("name"): t[0].get("unit") for t in root.iter("SimpleType")}
        elements = [(v, v[0], v[0].tag) for v in root.iter("ScalarVariable")
                    if v.get("causality") == "parameter"]
    out = {}
    for var, typed, tag in elements:
        out[var.get("name")] = {
            "vr": var.get("valueReference"), "variability": var.get("variability"),
            "description": var.get("description"), "start": typed.get("start"),
            "min": typed.get("min") or "", "max": typed.get("max") or "",
            "type": typed.get("declaredType") or "",
            "unit": units.get(typed.get("declaredType"), "") or "", "tag": tag,
            "direct_unit": typed.get("unit"), "initial": var.get("initial"),
            "dimensions": [d.get("start") for d in var.iter("Dimension")]}
    array_names = {a["name"] for a in arrays}
    return {name: row for name, row in out.items() if name.split("[")[0] not in array_names}


@pytest.mark.parametrize("xml", [XML2, XML3], ids=["fmi2", "fmi3"])
def test_xml_parameters_are_the_table_attribute_by_attribute(table, arrays, xml):
    xml_rows = _xml_parameters(xml, arrays)
    assert list(xml_rows) == [r["name"] for r in table]  # same parameters, same order
    v3 = "fmi3" in str(xml.parent)
    tags = {"REAL": "Float64" if v3 else "Real", "INTEGER": "Int32" if v3 else "Integer"}
    for row in table:
        x = xml_rows[row["name"]]
        for attr in ["vr", "description", "min", "max", "type", "unit"]:
            assert x[attr] == row[attr], (row["name"], attr, x[attr], row[attr])
        assert x["tag"] == tags[row["kind"]], row["name"]
        assert x["variability"] == "fixed", row["name"]
        assert float(x["start"]) == float(row["start"]), row["name"]
        assert x["direct_unit"] is None, row["name"]
        # FMI 3.0's default initial of a fixed parameter is exact; FMI 2.0 states it.
        assert x["initial"] == (None if v3 else "exact"), row["name"]


@pytest.mark.parametrize("xml", [XML2, XML3], ids=["fmi2", "fmi3"])
def test_xml_arrays_are_the_table(arrays, xml):
    """FMI 3.0: one Float64 array of the table's length; FMI 2.0: the scalars name[1] ..
    name[N] with consecutive value references from the table's first; each with the table's
    start, declared type (unit), description, fixed, no min or max (rule FINITE)."""
    root = etree.parse(str(xml)).getroot()
    v3 = root.get("fmiVersion") == "3.0"
    every = _xml_parameters(xml)
    assert arrays and {a["rule"] for a in arrays} == {"FINITE"}
    for array in arrays:
        n = int(array["length"])
        expected = {"schedule": 16, "waypoint": 64}[array["name"].split("_")[0]]
        assert n == expected == len(array["start"]) and array["c_default"] == array["start"]
        if v3:
            elements = [(array["name"], every[array["name"]], int(array["vr"]))]
            assert every[array["name"]]["dimensions"] == [str(n)]
            assert [float(v) for v in every[array["name"]]["start"].split()] == array["start"]
        else:
            elements = [(f"{array['name']}[{i + 1}]", every[f"{array['name']}[{i + 1}]"],
                         int(array["first"]) + i) for i in range(n)]
            assert [float(x["start"]) for _, x, _ in elements] == array["start"]
        names = [name for name in every if name.split("[")[0] == array["name"]]
        assert names == [name for name, _, _ in elements]
        for name, x, vr in elements:
            assert int(x["vr"]) == vr and x["tag"] == ("Float64" if v3 else "Real"), name
            assert (x["type"], x["unit"], x["description"], x["variability"], x["min"],
                    x["max"]) == (array["type"], array["unit"], array["description"], "fixed",
                                  "", ""), name


def test_c_defaults_are_the_table_starts(table):
    for row in table:
        assert float(row["c_default"]) == float(row["start"]), row["name"]


def test_rules_agree_with_the_xml_bounds(table):
    for row in table:
        assert (row["min"], row["max"]) == RULE_BOUNDS[row["rule"]], row["name"]
        assert RULES[row["rule"]](float(row["start"])), row["name"]  # the default is valid


def test_c_validation_is_each_rule_on_both_sides_of_its_boundary(table):
    """controller_check_parameters on the defaults with one parameter set to each probe
    (-1, -1e-300, 0, 5e-324, 9.99e-7, 1e-6, 1, 2, 3, +-inf, nan): refused with the rule's
    wording exactly when the rule (written out above, not read from C) refuses."""
    refused = 0
    for row in table:
        for value, said in row["checks"].items():
            if said == "skip":   # an integer parameter, a probe that is not an integer
                continue
            if RULES[row["rule"]](value):
                extra = EXTRA_CHECKS.get((row["name"], value))
                assert said == "ok" if extra is None else said.startswith(extra), \
                    (row["name"], value, said)
            else:
                assert said == f"{row['name']} must be {RULE_TEXT[row['rule']]}", \
                    (row["name"], value, said)
                refused += 1
    assert refused > 40


def test_the_fmu_refuses_what_the_table_refuses(table):
    """Through fmpy: each parameter set to a value its rule refuses gives fmi2Error and the
    table's wording (the setter checks, so nothing is set)."""
    from helpers.controller_host import ERROR, VR, make_controller, status_of

    bad = {"FINITE": math.nan, "NONNEGATIVE": -1e-300, "POSITIVE": 0.0, "FREQUENCY": 9.99e-7,
           "LIMIT": 0.0,
           "LAW": 3, "SEED": -1, "SCHEDULE_COUNT": 17, "WAYPOINT_COUNT": 65}
    for row in table:
        host = make_controller(initialize=False)
        try:
            host.fmu.setupExperiment(startTime=0.0)
            host.fmu.enterInitializationMode()
            value = bad[row["rule"]]
            if row["kind"] == "INTEGER":
                call = lambda: host.fmu.setInteger([VR[row["name"]]], [value])  # noqa: E731
            else:
                call = lambda: host.fmu.setReal([VR[row["name"]]], [value])  # noqa: E731
            assert status_of(call) == ERROR, row["name"]
            assert f"{row['name']} must be {RULE_TEXT[row['rule']]}" in host.log[-1].message
        finally:
            host.free()


# ------------------------------------------------------------ Python against the C tables

def test_python_defaults_are_the_c_starts(table, plant_table):
    from harness import defaults
    from harness.fmu.plant import Tolerances
    from harness.parameters import FMU_NAMES, SleighParameters

    start = {r["name"]: float(r["start"]) for r in table}
    assert {"ki": defaults.KI, "kp": defaults.PD_KP, "kd": defaults.PD_KD,
            "turn_time": defaults.TURN_TIME, "heading_before": defaults.HEADING_BEFORE,
            "heading_after": defaults.HEADING_AFTER,
            "communication_step": defaults.COMMUNICATION_STEP,
            "forcing_frequency": defaults.FORCING_FREQUENCY} == {
        k: start[k] for k in ["ki", "kp", "kd", "turn_time", "heading_before", "heading_after",
                              "communication_step", "forcing_frequency"]}
    plant = {r["name"]: float(r["start"]) for r in plant_table}
    assert start["acceptance_radius"] == defaults.ACCEPTANCE_RADIUS
    assert start["wheel_offset"] == plant["b"]
    assert SleighParameters().fmu_values() == {n: plant[n] for n in FMU_NAMES.values()}
    assert (Tolerances().rel_tol, Tolerances().abs_tol) == (plant["rel_tol"], plant["abs_tol"])


def test_python_plant_rules_are_the_c_rules(plant_table):
    """SleighParameters refuses exactly what sleigh_parameters.h's rule refuses."""
    from harness.errors import InputError
    from harness.parameters import FMU_NAMES, POSITIVE_FIELDS, SleighParameters

    rules = {"POSITIVE": lambda x: math.isfinite(x) and x > 0.0,
             "NONNEGATIVE": RULES["NONNEGATIVE"], "FINITE": RULES["FINITE"]}
    by_name = {r["name"]: r for r in plant_table}
    assert set(POSITIVE_FIELDS) == {f for f, n in FMU_NAMES.items()
                                    if by_name[n]["rule"] == "POSITIVE"}
    for name in FMU_NAMES.values():
        for value in [-1.0, -1e-300, 0.0, 5e-324, 1.0, math.inf, -math.inf, math.nan]:
            ok = rules[by_name[name]["rule"]](value)
            try:
                SleighParameters(**{name: value})
            except InputError:
                assert not ok, (name, value)
            else:
                assert ok, (name, value)


#: The scenario keys that become controller parameters: (table, key) -> parameter.
SCENARIO_KEYS = {("forcing", "omega"): "forcing_frequency", ("heading", "ki"): "ki",
                 ("heading", "kp"): "kp", ("heading", "kd"): "kd",
                 ("heading", "torque_limit"): "torque_limit",
                 ("disturbance", "torque_noise"): "torque_noise",
                 ("forcing", "speed_gain"): "speed_gain", ("forcing", "speed_start"): "speed_start"}


def _toml_number(value: float) -> str:
    return {math.inf: "inf", -math.inf: "-inf"}.get(value, "nan" if math.isnan(value)
                                                    else repr(value))


def _scenario_with(section: str, key: str, value: float | int) -> str:
    text = replaced("omega = 1.0\n", "") if key == "omega" else GOOD
    if f"[{section}]\n" not in text:
        text += f"\n[{section}]\n"
    number = str(value) if isinstance(value, int) else _toml_number(value)
    return replaced(f"[{section}]\n", f"[{section}]\n{key} = {number}\n", text)


def test_the_scenario_reader_applies_the_c_rules(table, tmp_path):
    """Each scenario key that sets a controller parameter is accepted by the scenario reader
    exactly when the C table's rule accepts it (probes on both sides of each boundary)."""
    from harness.errors import HarnessError
    from harness.scenarios import load_scenario

    by_name = {r["name"]: r for r in table}
    for (section, key), parameter in SCENARIO_KEYS.items():
        rule = RULES[by_name[parameter]["rule"]]
        for value in by_name[parameter]["checks"]:
            path = tmp_path / "probe.toml"
            path.write_text(_scenario_with(section, key, value))
            try:
                load_scenario(path)
            except HarnessError as exc:
                if rule(value):  # only the reader's own check of the duration may refuse it
                    assert key == "omega" and "scenario.duration: must be at least one period" \
                        in str(exc), (key, value, str(exc))
                else:
                    assert f"{section}.{key}: must be" in str(exc), (key, value, str(exc))
            else:
                assert rule(value), (key, value)


def test_the_scenario_reader_applies_the_c_seed_rule(table, tmp_path):
    """disturbance.seed: an integer in the controller's Int32 range [0, 2^31 - 1]."""
    from harness.errors import HarnessError
    from harness.scenarios import load_scenario

    rule = RULES[{r["name"]: r for r in table}["seed"]["rule"]]
    for value in [-1, 0, 1, 2**31 - 1, 2**31, 2**62]:
        path = tmp_path / "probe.toml"
        path.write_text(_scenario_with("disturbance", "seed", value))
        try:
            load_scenario(path)
        except HarnessError as exc:
            assert not rule(value) and "disturbance.seed" in str(exc), (value, str(exc))
        else:
            assert rule(value), value


def test_sleigh_run_refuses_a_frequency_the_controller_refuses(tmp_path):
    """forcing.omega below the controller's 1e-6 rad/s: one line naming the key, exit 2."""
    path = tmp_path / "slow.toml"
    path.write_text(_scenario_with("forcing", "omega", 9e-7))
    run = subprocess.run([sys.executable, "-m", "harness", "run", str(path), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and "forcing.omega" in run.stderr
    assert "1e-06" in run.stderr and "9e-07" in run.stderr
    assert not (tmp_path / "out").exists()
