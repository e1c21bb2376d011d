"""The one parameter table (fmu/src/plant/sleigh_parameters.h) against both model
descriptions, attribute by attribute: value reference, start, min, max,
unit (through the declared type), causality, variability, description; and
against what the C code does with it (defaults, validation rule, the
serialised layout)."""
from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import pytest
from lxml import etree

from helpers.paths import C_INCLUDES, C_PLANT, ROOT

XML2 = ROOT / "fmu" / "modelDescription.xml"
XML3 = ROOT / "fmu" / "fmi3" / "modelDescription.xml"
FIELDS = ["vr", "name", "start", "type", "unit", "min", "max", "causality", "variability", "rule",
          "description", "c_default"]


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    cc = os.environ.get("CC", "cc")
    exe = tmp_path_factory.mktemp("params") / "print_parameters"
    src = C_PLANT
    subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Werror", *C_INCLUDES,
                    str(ROOT / "tests" / "c" / "print_parameters.c"), str(src / "sleigh_model.c"), str(src / "sleigh_math.c"),
                    "-o", str(exe), "-lm"], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    rows, count = [], None
    for line in out.splitlines():
        parts = line.split("|")
        if parts[0] == "count":
            count = (int(parts[1]), int(parts[2]))
        else:
            rows.append(dict(zip(FIELDS, parts)))
    assert count == (len(rows), len(rows))  # the struct has exactly the table's fields
    return rows


def _xml_parameters(xml: Path) -> dict[str, dict]:
    root = etree.parse(str(xml)).getroot()
    v3 = root.get("fmiVersion") == "3.0"
    if v3:
        units = {t.get("name"): t.get("unit") for t in root.iter("Float64Type")}
        elements = [(v, v) for v in root.find("ModelVariables") if v.get("causality") == "parameter"]
    else:
        units = {t.get("name"): t[0].get("unit") for t in root.iter("SimpleType")}
        elements = [(v, v[0]) for v in root.iter("ScalarVariable") if v.get("causality") == "parameter"]
    out = {}
    for var, typed in elements:
        out[var.get("name")] = {
            "vr": var.get("valueReference"), "causality": var.get("causality"),
            "variability": var.get("variability"), "description": var.get("description"),
            "start": typed.get("start"), "min": typed.get("min") or "", "max": typed.get("max") or "",
            "type": typed.get("declaredType"), "unit": units.get(typed.get("declaredType")),
            "direct_unit": typed.get("unit"), "initial": var.get("initial")}
    return out


@pytest.mark.parametrize("xml", [XML2, XML3], ids=["fmi2", "fmi3"])
def test_xml_parameters_are_the_table_attribute_by_attribute(table, xml):
    xml_rows = _xml_parameters(xml)
    assert list(xml_rows) == [r["name"] for r in table]  # same parameters, same order
    for row in table:
        x = xml_rows[row["name"]]
        for attr in ["vr", "causality", "variability", "description", "min", "max", "type", "unit"]:
            assert x[attr] == row[attr], (row["name"], attr, x[attr], row[attr])
        assert float(x["start"]) == float(row["start"]), row["name"]
        assert x["direct_unit"] is None and x["initial"] == "exact", row["name"]


def test_c_defaults_are_the_table_starts(table):
    for row in table:
        assert float(row["c_default"]) == float(row["start"]), row["name"]


def test_rules_agree_with_the_xml_min(table):
    """A rule >= 0 is declared as min="0", a rule > 0 as min="5e-324" (the smallest positive
    double: FMI's min is inclusive); a finite-only one has no min; a switch (0 or 1) min="0"
    and max="1"."""
    expected = {"POSITIVE": "5e-324", "NONNEGATIVE": "0", "FINITE": "", "SWITCH": "0"}
    assert float("5e-324") == math.ulp(0.0)
    for row in table:
        assert row["min"] == expected[row["rule"]], row["name"]
        if row["rule"] == "POSITIVE":
            assert float(row["start"]) > 0
        assert row["max"] == ("1" if row["rule"] == "SWITCH" else ""), row["name"]
        if row["min"]:
            assert float(row["start"]) >= float(row["min"])


def test_serialised_layout_follows_the_table(table):
    """tests/helpers/state_format.py's FIELDS (the documented format version 2)
    hold the parameters in the table's order."""
    from helpers.state_format import FIELDS as SERIAL_FIELDS, N_DOUBLES

    names = [r["name"] for r in table]
    start = SERIAL_FIELDS.index(names[0])
    assert SERIAL_FIELDS[start:start + len(names)] == names
    assert N_DOUBLES == len(SERIAL_FIELDS) == 1 + 7 + 4 + 4 + len(names) + 2


@pytest.mark.parametrize("rule, bad", [("POSITIVE", [0.0, -1.0, -1e-300]),
                                       ("NONNEGATIVE", [-1e-300, -1.0]),
                                       ("FINITE", []),
                                       ("SWITCH", [0.5, -1.0, 2.0, 1e-300])])
def test_the_fmu_enforces_each_rule(table, rule, bad, unzipped, model_description):
    """Finite values against the rule: refused at fmi2ExitInitializationMode
    with the table's wording; non-finite ones: refused when set."""
    from helpers.fmu_host import ERROR, VR, make_host, status_of

    text = {"POSITIVE": "finite and > 0", "NONNEGATIVE": "finite and >= 0", "FINITE": "finite",
            "SWITCH": "0 or 1"}[rule]
    for row in [r for r in table if r["rule"] == rule]:
        for value in bad + [math.inf, -math.inf, math.nan]:
            h = make_host(unzipped, model_description, initialize=False)
            try:
                h.fmu.setupExperiment(startTime=0.0)
                h.fmu.enterInitializationMode()
                h.clear_log()
                if math.isfinite(value):
                    h.fmu.setReal([VR[row["name"]]], [value])
                    assert status_of(h.fmu.exitInitializationMode) == ERROR, (row["name"], value)
                    assert h.log[0].message.endswith(f"{row['name']} must be {text}")
                else:
                    assert status_of(lambda: h.fmu.setReal([VR[row["name"]]], [value])) == ERROR
                    assert "is not finite" in h.log[0].message
            finally:
                h.free()
