"""Every model description the project ships (plant and controller, FMI 2.0 and 3.0: the
committed XMLs, the ones inside dist/*.fmu and inside the SSP archive's FMUs) is one that
FMI tools read: valid for the official XSDs (fmpy's copy) and free of the attributes the
Rust ``fmi`` crate 0.8.0 refuses (``UnknownField { name: "FmiFloat64", field: "unit" }``
on the FMI 3.0 controller's gains before they took their units from declared types)."""
from __future__ import annotations

import pytest
from lxml import etree

from helpers.model_descriptions import COMMITTED, all_model_descriptions, vendor_refusals

MODEL_DESCRIPTIONS = all_model_descriptions()


def test_every_shipped_model_description_is_under_test():
    labels = [label for label, _ in MODEL_DESCRIPTIONS]
    assert len(labels) >= len(COMMITTED) + 4 + 2, labels  # 4 dist FMUs, 2 in the SSP


@pytest.mark.parametrize("label, xml", MODEL_DESCRIPTIONS, ids=[m[0] for m in MODEL_DESCRIPTIONS])
def test_the_schema_and_the_rust_crate_accept_it(label, xml):
    assert vendor_refusals(xml) == [], label


def test_the_check_refuses_a_unit_on_a_float64():
    """The crate's rule is narrower than the XSD: a unit on an FMI 3.0 Float64 is valid XML
    for the schema and still refused."""
    root = etree.fromstring(COMMITTED[3].read_bytes())
    ki = next(v for v in root.iter("Float64") if v.get("name") == "ki")
    ki.set("unit", "N.m/(rad.s)")
    ki.attrib.pop("declaredType", None)
    problems = vendor_refusals(etree.tostring(root))
    assert len(problems) == 1 and "<Float64 name='ki'> has unit=" in problems[0], problems


def test_the_rust_fmi_crate_reads_every_model_description(tmp_path):
    """The real thing: fmi 0.8.0 parses every XML and imports every FMU (unzips it and
    parses its modelDescription.xml), the SSP's included."""
    import subprocess
    import zipfile

    from helpers.fmi_crate import checker
    from helpers.paths import ROOT, SSP_PATH

    program, why = checker()
    if program is None:
        pytest.skip(why)
    paths = [str(p) for p in COMMITTED] + [str(p) for p in sorted((ROOT / "dist").glob("*.fmu"))]
    with zipfile.ZipFile(SSP_PATH) as ssp:
        for name in ssp.namelist():
            if name.endswith(".fmu"):
                inner = tmp_path / name.replace("/", "_")
                inner.write_bytes(ssp.read(name))
                paths.append(str(inner))
    run = subprocess.run([str(program), *paths], capture_output=True, text=True, timeout=120)
    lines = run.stdout.splitlines()
    assert run.returncode == 0 and lines == [f"ok {p}" for p in paths], run.stdout + run.stderr


def test_the_rust_fmi_crate_refuses_a_unit_on_a_float64(tmp_path):
    """What it said of the FMI 3.0 controller before its gains took declared types."""
    import subprocess

    from helpers.fmi_crate import checker

    program, why = checker()
    if program is None:
        pytest.skip(why)
    root = etree.fromstring(COMMITTED[3].read_bytes())
    ki = next(v for v in root.iter("Float64") if v.get("name") == "ki")
    ki.set("unit", "N.m/(rad.s)")
    ki.attrib.pop("declaredType", None)
    xml = tmp_path / "modelDescription.xml"
    xml.write_bytes(etree.tostring(root))
    run = subprocess.run([str(program), str(xml)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 1 and 'UnknownField { name: "FmiFloat64", field: "unit" }' in run.stdout, \
        run.stdout
