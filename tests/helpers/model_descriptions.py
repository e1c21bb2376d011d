"""Every model description the project ships: the committed ones (plant and controller,
FMI 2.0 and 3.0), the one inside every dist/*.fmu and inside every FMU of the SSP archive.

:func:`vendor_refusals` checks one against the official FMI schema (fmpy's copy of the
XSDs) and against the narrower attribute sets of the Rust ``fmi`` crate 0.8.0, whose
parser (``fmi-schema`` 0.8.0, ``hard_xml`` with ``strict(unknown_attribute)``) refuses
every attribute it has no field for, as ``UnknownField { name, field }``, even where the
XSD allows it (``unit`` on an FMI 3.0 ``<Float64>``: the unit belongs to its declared type).
"""
from __future__ import annotations

import io
import zipfile
from functools import lru_cache
from pathlib import Path

import fmpy
from lxml import etree

from .paths import ROOT, SSP_PATH

__all__ = ["COMMITTED", "all_model_descriptions", "vendor_refusals"]

COMMITTED = (ROOT / "fmu" / "modelDescription.xml", ROOT / "fmu" / "fmi3" / "modelDescription.xml",
             ROOT / "fmu" / "controller" / "fmi2" / "modelDescription.xml",
             ROOT / "fmu" / "controller" / "fmi3" / "modelDescription.xml")

_FLOAT3 = frozenset({"name", "valueReference", "description", "causality", "variability",
                     "canHandleMultipleSetPerTimeInstant", "clocks", "declaredType",
                     "intermediateUpdate", "previous", "start", "initial", "min", "max",
                     "derivative", "reinit"})
_INTEGER3 = (_FLOAT3 - {"derivative", "reinit"}) | {"quantity"}
#: (fmiVersion, element) -> the attributes fmi-schema 0.8.0 reads, where they are fewer
#: than the XSD's (an FMI 3.0 float variable: no quantity, unit, displayUnit,
#: relativeQuantity, unbounded, nominal; an FMI 3.0 BaseUnit reads "a" and "k", not the
#: XSD's "A" and "K"; an FMI 2.0 ScalarVariable: no canHandleMultipleSetPerTimeInstant).
CRATE_ATTRIBUTES = {
    ("3.0", "Float32"): _FLOAT3, ("3.0", "Float64"): _FLOAT3,
    **{("3.0", t): _INTEGER3 for t in ("Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
                                       "Int64", "UInt64")},
    ("3.0", "BaseUnit"): frozenset({"kg", "m", "s", "mol", "cd", "rad", "factor", "offset"}),
    ("2.0", "ScalarVariable"): frozenset({"name", "valueReference", "description", "causality",
                                          "variability", "initial"}),
}


def _inner_fmus(archive: Path) -> list[tuple[str, bytes]]:
    with zipfile.ZipFile(archive) as ssp:
        return [(f"{archive.name}!{name}", ssp.read(name)) for name in sorted(ssp.namelist())
                if name.endswith(".fmu")]


def _model_description(fmu: bytes) -> bytes:
    with zipfile.ZipFile(io.BytesIO(fmu)) as archive:
        return archive.read("modelDescription.xml")


def all_model_descriptions() -> list[tuple[str, bytes]]:
    """(label, XML bytes) of every model description: committed, in dist/*.fmu, in the SSP."""
    found = [(str(p.relative_to(ROOT)), p.read_bytes()) for p in COMMITTED]
    fmus = [(f"dist/{p.name}", p.read_bytes()) for p in sorted((ROOT / "dist").glob("*.fmu"))]
    if SSP_PATH.is_file():
        fmus += _inner_fmus(SSP_PATH)
    found += [(f"{label}!modelDescription.xml", _model_description(data)) for label, data in fmus]
    return found


@lru_cache(maxsize=None)
def _schema(version: str) -> etree.XMLSchema:
    folder = Path(fmpy.__file__).parent / "schema" / ("fmi2" if version == "2.0" else "fmi3")
    name = "fmi2ModelDescription.xsd" if version == "2.0" else "fmi3ModelDescription.xsd"
    return etree.XMLSchema(etree.parse(str(folder / name)))


def vendor_refusals(xml: bytes) -> list[str]:
    """What the FMI schema and the Rust crate's parser refuse in ``xml`` (empty: nothing)."""
    document = etree.fromstring(xml)
    version = document.get("fmiVersion", "")
    if version not in ("2.0", "3.0"):
        return [f"fmiVersion {version!r}"]
    schema = _schema(version)
    problems = [] if schema.validate(document) else [
        f"XSD line {e.line}: {e.message}" for e in schema.error_log]
    for element in document.iter(etree.Element):
        allowed = CRATE_ATTRIBUTES.get((version, element.tag))
        for attribute in sorted(set(element.attrib) - allowed if allowed is not None else ()):
            problems.append(f"line {element.sourceline}: <{element.tag} name={element.get('name')!r}> "
                            f"has {attribute}=, which fmi-schema 0.8.0 refuses")
    return problems
