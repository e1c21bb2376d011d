"""The model description: valid for fmpy and the FMI 2.0 schema, in sync with
the C variable table, and with a ModelStructure that matches the Jacobian."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path
from xml.etree import ElementTree

import fmpy
from lxml import etree

from helpers.paths import C_INCLUDES, C_PLANT, ROOT
from helpers.fmu_host import STATES, VR, make_host

XML = ROOT / "fmu" / "modelDescription.xml"


def test_fmpy_validate_finds_no_problem(fmu_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu_path)) == []


def test_xml_validates_against_fmi2_schema():
    schema_dir = Path(fmpy.__file__).parent / "schema" / "fmi2"
    schema = etree.XMLSchema(etree.parse(str(schema_dir / "fmi2ModelDescription.xsd")))
    doc = etree.parse(str(XML))
    assert schema.validate(doc), schema.error_log


def test_packed_model_description_is_the_committed_one(unzipped):
    assert (Path(unzipped) / "modelDescription.xml").read_bytes() == XML.read_bytes()


def test_source_files_are_packed_and_compile(unzipped, tmp_path):
    """Everything in <SourceFiles> is in sources/, and they build on their own."""
    root = ElementTree.parse(XML).getroot()
    names = sorted({f.get("name") for f in root.iter("File")})
    sources = Path(unzipped) / "sources"
    for name in names:
        assert (sources / name).is_file(), name
    headers = Path(fmpy.__file__).parent / "c-code"
    cc = os.environ.get("CC", "cc")
    # --no-undefined: a source missing from the list fails the link.
    subprocess.run([cc, "-std=c99", "-shared", "-fPIC", f"-I{headers}", f"-I{sources}",
                    *[str(sources / n) for n in names], "-o", str(tmp_path / "x.so"),
                    "-Wl,--no-undefined", "-lm"], check=True)


def _c_table(tmp_path) -> dict[str, dict]:
    cc = os.environ.get("CC", "cc")
    exe = tmp_path / "print_variables"
    src = C_PLANT
    subprocess.run([cc, "-std=c99", "-Wall", "-Werror", *C_INCLUDES,
                    str(ROOT / "tests" / "c" / "print_variables.c"), str(src / "sleigh_model.c"), str(src / "sleigh_math.c"),
                    "-o", str(exe), "-lm"], check=True)
    lines = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split("\n")
    table = {}
    for line in filter(None, lines):
        fields = line.split("|")
        if fields[0] == "guid":
            table["__guid__"] = fields[1]
            continue
        vr, name, kind, start, slot = fields
        table[name] = {"vr": int(vr), "kind": kind, "start": start, "slot": int(slot)}
    return table


def test_every_value_reference_matches_the_c_code(tmp_path, model_description):
    table = _c_table(tmp_path)
    assert table.pop("__guid__") == model_description.guid
    xml_vars = {v.name: v for v in model_description.modelVariables}
    assert set(xml_vars) == set(table), set(xml_vars) ^ set(table)
    kinds = {"input": "input", "parameter": "parameter"}
    for name, c in table.items():
        v = xml_vars[name]
        assert v.valueReference == c["vr"], name
        if c["kind"] == "state":
            assert v.causality == "output" and v.initial == "exact", name
        elif c["kind"] == "derivative":
            assert v.derivative is not None and v.derivative.name == STATES[c["slot"]], name
        elif c["kind"] == "output":
            assert v.causality == "output" and v.initial == "calculated", name
        else:
            assert v.causality == kinds[c["kind"]], name
        # Start values in C must equal the XML's (fmpy does not apply them).
        if c["start"] == "":
            assert v.start is None, name
        else:
            assert float(v.start) == float(c["start"]), name


def test_model_structure_matches_the_jacobian(unzipped, model_description):
    """Declared Outputs/Derivatives dependencies are exactly the structural
    nonzeros of the directional derivatives at a generic point."""
    host = make_host(unzipped, model_description, "ME",
                     start={"u": 0.3, "omega": -0.7, "theta": 0.4, "x": 1.0, "y": 2.0,
                            "phi": 0.1, "phi_dot": 0.9, "tau": 0.25, "forcing_amplitude": 2.0})
    variables = model_description.modelVariables
    knowns = [VR["tau"]] + [VR[s] for s in STATES]
    ms = model_description
    try:
        for unknown in list(ms.outputs) + list(ms.derivatives):
            vr = unknown.variable.valueReference
            row = [host.fmu.getDirectionalDerivative([vr], [k], [1.0])[0] for k in knowns]
            actual = {knowns[i] for i, x in enumerate(row) if x != 0.0}
            declared = {d.valueReference for d in unknown.dependencies}
            assert actual == declared, unknown.variable.name
    finally:
        host.free()
    assert variables  # the description was read


def test_initial_unknowns_are_derivatives_and_calculated_outputs(model_description):
    names = {u.variable.name for u in model_description.initialUnknowns}
    assert names == ({f"der({s})" for s in STATES} | {"kinetic_energy", "constraint_force"}
                     | {"du_du0", "du_domega0", "domega_du0", "domega_domega0"})
    for u in model_description.initialUnknowns:
        for d in u.dependencies:
            assert d.initial == "exact" or d.causality in ("input", "parameter"), d.name


def test_build_is_idempotent():
    """A second ./build.sh changes nothing in dist/."""
    fmu = ROOT / "dist" / "ChaplyginSleigh.fmu"
    before = fmu.read_bytes()
    subprocess.run([str(ROOT / "build.sh")], check=True, capture_output=True)
    assert fmu.read_bytes() == before
