"""The closed-loop turn as an SSP 1.0 system: write ``SleighTurn.ssp`` and read any SSP
archive of FMI 2.0 components back into a :class:`SystemDescription`.

The archive (SSP 1.0, validated against the SSP 1.0.1 schemas by a test):

* ``SystemStructure.ssd``: one system of two components, ``plant`` (the sleigh FMU) and
  ``controller`` (the controller FMU), the three connections ``plant.theta ->
  controller.theta``, ``plant.omega -> controller.omega``, ``controller.tau -> plant.tau``,
  each component's parameters as an inline ``ParameterValues`` binding (one parameter-set
  name for every component), the units of every connector and Real parameter (``ssc:Real
  unit=``, ``ssv:Real unit=``, defined with their SI exponents in ``ssd:Units`` and in each
  set's ``ssv:Units``), and a ``DefaultExperiment`` (0 to 300 s) whose OSP annotation gives
  libcosim its base step (SSP 1.0 has no element for a step);
* ``resources/ChaplyginSleigh.fmu`` and ``resources/SleighController.fmu``.

Connectors are declared for every output a master records (``u, omega, theta, x, y`` of
the plant, ``tau, theta_mean, heading_torque, theta_reference`` of the controller), so a
tool that records connectors (fmpy's ``simulate_ssp``) records what the metrics need.
"""
from __future__ import annotations

import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping
from xml.etree import ElementTree as ET

from ..errors import SspError
from ..fileio import atomic_write_bytes
from ..fmu.archive import check_archive, check_member_name, read_member
from ..fmu.packaging import deterministic_zip

__all__ = ["SSD", "SSC", "SSV", "OSP", "BASE_UNITS", "Unit", "Component", "Connection", "SystemDescription",
           "write_ssp", "read_ssp", "ssd_bytes", "PLANT_CONNECTORS", "CONTROLLER_CONNECTORS"]

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
FMU_TYPE = "application/x-fmu-sharedlibrary"

#: (name, kind) of the connectors declared per component.
PLANT_CONNECTORS = (("tau", "input"), ("theta", "output"), ("omega", "output"),
                    ("u", "output"), ("x", "output"), ("y", "output"))
CONTROLLER_CONNECTORS = (("theta", "input"), ("omega", "input"), ("tau", "output"),
                         ("theta_mean", "output"), ("heading_torque", "output"),
                         ("theta_reference", "output"))


#: The SI base units of ``ssc:BaseUnit``, as the schema names them.
BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class Unit:
    """A unit definition: ``name`` and its SI base-unit ``exponents`` (base unit -> nonzero
    exponent), value in SI = ``factor`` * value + ``offset``."""

    name: str
    exponents: Mapping[str, int] = field(default_factory=dict)
    factor: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Component:
    """One FMU component: ``name``, ``source`` (path inside the archive), declared
    ``connectors`` ((name, kind) pairs), its bound ``parameters`` (name -> float or
    int) and the ``units`` of its connectors and Real parameters (name -> unit name)."""

    name: str
    source: str
    connectors: tuple[tuple[str, str], ...] = ()
    parameters: Mapping[str, float | int] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    start_element: str
    start_connector: str
    end_element: str
    end_connector: str


@dataclass(frozen=True)
class SystemDescription:
    """What a master needs from an SSP archive."""

    name: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    start_time: float = 0.0
    stop_time: float = 300.0
    step: float | None = None   # libcosim's base step from the annotation, if any
    units: tuple[Unit, ...] = ()   # the definitions of the components' units
    parameter_set: str | None = None   # the one name of every component's set (None: name)

    def component(self, name: str) -> Component:
        for component in self.components:
            if component.name == name:
                return component
        raise SspError(f"the system {self.name!r} has no component {name!r}")


def _q(namespace: str, tag: str) -> str:
    return f"{{{namespace}}}{tag}"


def _number(value: float | int) -> tuple[str, str]:
    """(ssv type, xs:double or xs:int text)."""
    if isinstance(value, bool):
        return "Boolean", "true" if value else "false"
    if isinstance(value, int):
        return "Integer", str(value)
    value = float(value)
    if math.isinf(value):
        return "Real", "INF" if value > 0 else "-INF"
    return "Real", repr(value)


def _units_element(parent: ET.Element, namespace: str, units: list[Unit]) -> None:
    """``Units`` (of ``namespace``: ssd or ssv) with an ``ssc:Unit`` per unit."""
    if not units:
        return
    element = ET.SubElement(parent, _q(namespace, "Units"))
    for unit in units:
        u = ET.SubElement(element, _q(SSC, "Unit"), {"name": unit.name})
        base = {k: str(unit.exponents[k]) for k in BASE_UNITS if unit.exponents.get(k)}
        if unit.factor != 1.0:
            base["factor"] = repr(float(unit.factor))
        if unit.offset != 0.0:
            base["offset"] = repr(float(unit.offset))
        ET.SubElement(u, _q(SSC, "BaseUnit"), base)


def ssd_bytes(system: SystemDescription) -> bytes:
    """The ``SystemStructure.ssd`` of ``system`` (UTF-8 XML)."""
    for prefix, uri in (("ssd", SSD), ("ssc", SSC), ("ssv", SSV), ("osp", OSP)):
        ET.register_namespace(prefix, uri)
    definitions = {unit.name: unit for unit in system.units}
    for component in system.components:
        for name, unit in component.units.items():
            if unit not in definitions:
                raise SspError(f"component {component.name!r}: {name} has the unit {unit!r}, "
                               "which the system does not define")

    def defined(names) -> list[Unit]:
        used = set(names)
        return [unit for unit in system.units if unit.name in used]

    set_name = system.parameter_set or system.name
    used_units: set[str] = set()
    root = ET.Element(_q(SSD, "SystemStructureDescription"),
                      {"version": "1.0", "name": system.name})
    sys_element = ET.SubElement(root, _q(SSD, "System"), {"name": system.name})
    elements = ET.SubElement(sys_element, _q(SSD, "Elements"))
    for component in system.components:
        c = ET.SubElement(elements, _q(SSD, "Component"),
                          {"name": component.name, "type": FMU_TYPE, "source": component.source})
        connectors = ET.SubElement(c, _q(SSD, "Connectors"))
        for name, kind in component.connectors:
            connector = ET.SubElement(connectors, _q(SSD, "Connector"), {"name": name, "kind": kind})
            unit = component.units.get(name)
            ET.SubElement(connector, _q(SSC, "Real"), {"unit": unit} if unit else {})
            used_units.update([unit] if unit else [])
        if component.parameters:
            bindings = ET.SubElement(c, _q(SSD, "ParameterBindings"))
            binding = ET.SubElement(bindings, _q(SSD, "ParameterBinding"))
            values = ET.SubElement(binding, _q(SSD, "ParameterValues"))
            parameter_set = ET.SubElement(values, _q(SSV, "ParameterSet"),
                                          {"version": "1.0", "name": set_name})
            parameters = ET.SubElement(parameter_set, _q(SSV, "Parameters"))
            set_units = []
            for name, value in component.parameters.items():
                kind, text = _number(value)
                parameter = ET.SubElement(parameters, _q(SSV, "Parameter"), {"name": name})
                attributes = {"value": text}
                if kind == "Real" and component.units.get(name):
                    attributes["unit"] = component.units[name]
                    set_units.append(component.units[name])
                ET.SubElement(parameter, _q(SSV, kind), attributes)
            _units_element(parameter_set, SSV, defined(set_units))
            used_units.update(set_units)
    connections = ET.SubElement(sys_element, _q(SSD, "Connections"))
    for link in system.connections:
        ET.SubElement(connections, _q(SSD, "Connection"), {
            "startElement": link.start_element, "startConnector": link.start_connector,
            "endElement": link.end_element, "endConnector": link.end_connector})
    _units_element(root, SSD, defined(used_units))
    experiment = ET.SubElement(root, _q(SSD, "DefaultExperiment"),
                               {"startTime": repr(float(system.start_time)),
                                "stopTime": repr(float(system.stop_time))})
    if system.step is not None:
        annotations = ET.SubElement(experiment, _q(SSD, "Annotations"))
        annotation = ET.SubElement(annotations, _q(SSC, "Annotation"),
                                   {"type": "com.opensimulationplatform"})
        algorithm = ET.SubElement(annotation, _q(OSP, "Algorithm"))
        ET.SubElement(algorithm, _q(OSP, "FixedStepAlgorithm"),
                      {"baseStepSize": repr(float(system.step))})
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def write_ssp(path: str | Path, system: SystemDescription,
              resources: Mapping[str, str | Path]) -> Path:
    """Write the archive: the SSD and each ``resources`` entry (archive path -> file).

    Deterministic (fixed timestamps, sorted entries) and rewritten only when its bytes
    change."""
    entries = {"SystemStructure.ssd": ssd_bytes(system)}
    for name, source in resources.items():
        try:
            entries[name] = Path(source).read_bytes()
        except OSError as exc:
            raise SspError(f"cannot read {source}: {exc.strerror}") from None
    for component in system.components:
        if component.source not in entries:
            raise SspError(f"component {component.name!r}: {component.source} is not in "
                               "the archive's resources")
    out = Path(path)
    data = deterministic_zip(entries)
    if not (out.is_file() and out.read_bytes() == data):
        out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(out, data)   # a temporary name, then renamed: never half an archive
    return out


#: The range of an SSV Integer (xs:int) and of an FMI 2.0 fmi2Integer (C int).
INT32_MIN, INT32_MAX = -2**31, 2**31 - 1


def _parse_value(kind: str, text: str | None, where: str) -> float | int:
    if text is None:
        raise SspError(f"{where}: no value")
    try:
        if kind == "Real":
            return float(text)
        if kind == "Integer":
            number = int(text)
            if not INT32_MIN <= number <= INT32_MAX:
                raise SspError(f"{where}: Integer value {text!r} is outside the 32-bit range "
                               f"[{INT32_MIN}, {INT32_MAX}]")
            return number
        if kind == "Boolean":
            return text.strip() in ("true", "1")
    except ValueError:
        pass
    raise SspError(f"{where}: cannot read {kind} value {text!r}")


def _time(text: str | None, default: float, where: str) -> float:
    """A finite time [s] from an attribute (``default`` when absent)."""
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        raise SspError(f"{where}: cannot read {text!r} as a number of seconds") from None
    if not math.isfinite(value):
        raise SspError(f"{where} must be finite, got {text!r}")
    return value


def read_ssp(path: str | Path) -> SystemDescription:
    """The system in the archive's ``SystemStructure.ssd`` (FMU components with inline
    ParameterValues bindings, connections, DefaultExperiment).

    The archive and each component's FMU inside it are checked first
    (:func:`harness.fmu.archive.check_archive`: names inside the folder, no symlinks, sizes
    capped, also while inflating), so that a master handed the archive afterwards (fmpy,
    libcosim) unpacks nothing hostile."""
    path = Path(path)
    infos = check_archive(path, SspError)
    names = {info.filename for info in infos}
    if "SystemStructure.ssd" not in names:
        raise SspError(f"{path}: not an SSP archive with a SystemStructure.ssd")
    text = read_member(path, "SystemStructure.ssd", SspError)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SspError(f"{path}: SystemStructure.ssd is not XML: {exc}") from None
    ns = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "osp": OSP}
    system = root.find("ssd:System", ns)
    if root.tag != _q(SSD, "SystemStructureDescription") or system is None:
        raise SspError(f"{path}: SystemStructure.ssd has no SSP 1.0 ssd:System")
    components = []
    for c in system.findall("ssd:Elements/ssd:Component", ns):
        name, source = c.get("name"), c.get("source")
        if not name or not source:
            raise SspError(f"{path}: a component without name or source")
        check_member_name(source, path, SspError, f"component {name!r} source")
        if source not in names:
            raise SspError(f"{path}: component {name!r}: {source} is not in the archive")
        with zipfile.ZipFile(path) as archive, archive.open(source) as fmu:
            check_archive(fmu, SspError, label=f"{path}: {source}")
        connectors = tuple((k.get("name", ""), k.get("kind", ""))
                           for k in c.findall("ssd:Connectors/ssd:Connector", ns))
        parameters: dict[str, float | int] = {}
        for binding in c.findall("ssd:ParameterBindings/ssd:ParameterBinding", ns):
            if binding.get("source"):
                raise SspError(f"{path}: component {name!r}: only inline ParameterValues "
                                   "bindings are read")
            for p in binding.findall("ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/"
                                     "ssv:Parameter", ns):
                for kind in ("Real", "Integer", "Boolean"):
                    entry = p.find(f"ssv:{kind}", ns)
                    if entry is not None:
                        parameters[p.get("name", "")] = _parse_value(
                            kind, entry.get("value"), f"{path}: {name}.{p.get('name')}")
                        break
        components.append(Component(name, source, connectors, parameters))
    connections = tuple(Connection(k.get("startElement", ""), k.get("startConnector", ""),
                                   k.get("endElement", ""), k.get("endConnector", ""))
                        for k in system.findall("ssd:Connections/ssd:Connection", ns))
    known = {c.name for c in components}
    for link in connections:
        for element in (link.start_element, link.end_element):
            if element not in known:
                raise SspError(f"{path}: a connection names the unknown component {element!r}")
    experiment = root.find("ssd:DefaultExperiment", ns)
    attributes = experiment.attrib if experiment is not None else {}
    start = _time(attributes.get("startTime"), 0.0, f"{path}: DefaultExperiment startTime")
    stop = _time(attributes.get("stopTime"), 300.0, f"{path}: DefaultExperiment stopTime")
    if not stop > start:
        raise SspError(f"{path}: DefaultExperiment stopTime {stop!r} s is not after startTime "
                       f"{start!r} s")
    step = None
    fixed = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                      "osp:FixedStepAlgorithm", ns)
    if fixed is not None and fixed.get("baseStepSize"):
        step = _time(fixed.get("baseStepSize"), 0.0, f"{path}: baseStepSize")
        if not step > 0.0:
            raise SspError(f"{path}: baseStepSize must be > 0 s, got {fixed.get('baseStepSize')!r}")
    return SystemDescription(root.get("name", system.get("name", "system")), tuple(components),
                             connections, start, stop, step)
