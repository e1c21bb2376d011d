"""What the turn's SSD (dist/SleighTurn.ssp, written by harness/system/turn.py) tells a tool:
the units of its 12 connectors and 16 Real parameter values (the FMUs' own, defined with
their SI exponents), one parameter-set name for both components (Ecos applies only the
set it is asked for), and the step where SSP 1.0 tools look for one.  The SSD and each
inline parameter set validate against the SSP 1.0.1 schemas.  Before: no unit anywhere,
the sets named "plant-parameters" and "controller-parameters"."""
from __future__ import annotations

import io
import zipfile
from pathlib import Path

import fmpy.ssp
import pytest
from fmpy import read_model_description
from lxml import etree

from harness.system.ssp import OSP, SSC, SSD, SSV, read_ssp
from helpers.paths import SSP_PATH, SSP_SCHEMA_DIR

BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")  # ssc:BaseUnit's exponents
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "osp": OSP}
SCHEMA_DIRS = [Path(fmpy.ssp.__file__).parent / "schema"] + (
    [SSP_SCHEMA_DIR] if SSP_SCHEMA_DIR.is_dir() else [])


@pytest.fixture(scope="module")
def archive():
    with zipfile.ZipFile(SSP_PATH) as ssp:
        return {name: ssp.read(name) for name in ssp.namelist()}


@pytest.fixture(scope="module")
def ssd(archive):
    return etree.fromstring(archive["SystemStructure.ssd"])


def _fmu_units(data: bytes) -> tuple[dict[str, str], dict[str, dict[str, float]]]:
    """(variable -> unit, unit -> SI exponents, factor and offset) from the FMU itself."""
    md = read_model_description(io.BytesIO(data), validate=False)
    units = {v.name: v.unit or v.declaredType.unit for v in md.modelVariables
             if v.unit or (v.declaredType is not None and v.declaredType.unit)}
    definitions = {u.name: {k: getattr(u.baseUnit, k) for k in (*BASE_UNITS, "factor", "offset")}
                   for u in md.unitDefinitions}
    return units, definitions


def _definitions(units_element) -> dict[str, dict[str, float]]:
    out = {}
    for unit in units_element.findall("ssc:Unit", NS):
        base = unit.find("ssc:BaseUnit", NS)
        out[unit.get("name")] = {k: float(base.get(k, {"factor": 1}.get(k, 0)))
                                 for k in (*BASE_UNITS, "factor", "offset")}
    return out


@pytest.mark.parametrize("schema_dir", SCHEMA_DIRS, ids=lambda p: p.parent.name)
def test_the_ssd_and_its_parameter_sets_validate_against_the_ssp_1_0_schemas(ssd, schema_dir):
    """The SSD's schema takes an inline ParameterSet as xs:any (XML Schema 1.0): each set is
    validated against SystemStructureParameterValues.xsd on its own."""
    description = etree.XMLSchema(etree.parse(str(schema_dir / "SystemStructureDescription.xsd")))
    assert description.validate(ssd), str(description.error_log)
    values = etree.XMLSchema(etree.parse(str(schema_dir / "SystemStructureParameterValues.xsd")))
    sets = ssd.findall(".//ssv:ParameterSet", NS)
    assert len(sets) == 2
    for parameter_set in sets:
        assert values.validate(etree.ElementTree(parameter_set)), str(values.error_log)


def test_every_connector_and_real_parameter_carries_its_fmus_unit(ssd, archive):
    top = _definitions(ssd.find("ssd:Units", NS))
    connectors = reals = 0
    for component in ssd.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        units, definitions = _fmu_units(archive[component.get("source")])
        for connector in component.findall("ssd:Connectors/ssd:Connector", NS):
            unit = connector.find("ssc:Real", NS).get("unit")
            assert unit == units[connector.get("name")], (component.get("name"), connector.get("name"))
            assert top[unit] == definitions[unit], unit
            connectors += 1
        parameter_set = component.find(".//ssv:ParameterSet", NS)
        own = _definitions(parameter_set.find("ssv:Units", NS))
        for parameter in parameter_set.findall("ssv:Parameters/ssv:Parameter", NS):
            real = parameter.find("ssv:Real", NS)
            if real is None:
                assert parameter.find("ssv:Integer", NS) is not None  # law: no unit in SSP
                continue
            unit = real.get("unit")
            assert unit == units[parameter.get("name")], (component.get("name"), parameter.get("name"))
            assert own[unit] == top.get(unit, own[unit]) == definitions[unit], unit
            reals += 1
    assert (connectors, reals) == (12, 16)


def test_both_components_bind_one_parameter_set_name(ssd):
    names = [s.get("name") for s in ssd.findall(".//ssv:ParameterSet", NS)]
    assert names == ["SleighTurn", "SleighTurn"]


def test_the_step_is_libcosims_annotation_and_the_controllers_binding(ssd):
    """SSP 1.0's DefaultExperiment has startTime and stopTime only: the step is in the OSP
    annotation (libcosim, the harness) and in the controller's communication_step."""
    experiment = ssd.find("ssd:DefaultExperiment", NS)
    assert set(experiment.attrib) == {"startTime", "stopTime"}
    fixed = experiment.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    system = read_ssp(SSP_PATH)
    assert float(fixed.get("baseStepSize")) == system.step == 0.05
    assert system.component("controller").parameters["communication_step"] == system.step
