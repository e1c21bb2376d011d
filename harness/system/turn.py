"""The paper's turn (Section 6.2) as an SSP system: the plant FMU, the controller FMU, the
three connections and the turn's parameters (:func:`turn_system`), written to
``dist/SleighTurn.ssp`` by ``build.sh`` (``python -m harness.system.turn``) and copied into
``harness/data/`` (shipped in the wheel: :func:`default_ssp_path`).

The feedforward amplitude is computed here (harmonic balance (16)+(23) for ``vnet``, or
``TurnConfig.amplitude``) and written into the controller's parameter values: the
controller FMU itself knows no physics.

The units of the connectors and parameters are the FMUs' own (:func:`with_fmu_units`: each
variable's unit, through its declared type, and its definition in the model description's
``UnitDefinitions``); both components' parameter sets are named ``SleighTurn``.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from importlib import resources
from pathlib import Path
from typing import Mapping

from .. import defaults
from ..fmu.plant import Tolerances
from ..parameters import SleighParameters
from ..simulation.turn import LAW_INTEGRAL, TurnConfig, controller_values
from ..errors import SspError
from .ssp import (BASE_UNITS, CONTROLLER_CONNECTORS, PLANT_CONNECTORS, Component, Connection,
                  SystemDescription, Unit, write_ssp)

__all__ = ["turn_system", "write_turn_ssp", "default_ssp_path", "with_fmu_units", "fmu_units", "PLANT_SOURCE",
           "CONTROLLER_SOURCE", "LAW_INTEGRAL"]

PLANT_SOURCE = "resources/ChaplyginSleigh.fmu"
CONTROLLER_SOURCE = "resources/SleighController.fmu"


def default_ssp_path() -> Path:
    """The turn's SSP archive packaged as data of the ``harness`` package (``harness/data/``,
    copied there by ``./build.sh`` and shipped inside the wheel): ``sleigh system``'s
    default, wherever it is run from."""
    return Path(str(resources.files("harness") / "data" / defaults.SSP_FILE_NAME))


def turn_system(config: TurnConfig = TurnConfig(),
                params: SleighParameters = SleighParameters(),
                tolerances: Tolerances = Tolerances()) -> SystemDescription:
    """The SSP system of the turn ``config`` (from rest, the plant's built-in forcing 0)."""
    plant = Component("plant", PLANT_SOURCE, PLANT_CONNECTORS, {
        **params.fmu_values(),   # m, I, I_r, b, c
        "forcing_amplitude": 0.0, "rel_tol": tolerances.rel_tol, "abs_tol": tolerances.abs_tol})
    controller = Component("controller", CONTROLLER_SOURCE, CONTROLLER_CONNECTORS,
                           controller_values(config, config.resolved_amplitude()))
    connections = (Connection("plant", "theta", "controller", "theta"),
                   Connection("plant", "omega", "controller", "omega"),
                   Connection("controller", "tau", "plant", "tau"))
    return SystemDescription("SleighTurn", (plant, controller), connections, 0.0,
                             config.duration, config.step)


def fmu_units(fmu: str | Path) -> tuple[dict[str, str], dict[str, Unit]]:
    """(variable name -> unit name, unit name -> definition) from the FMU's model
    description: a variable's own unit, else its declared type's."""
    from fmpy import read_model_description

    try:
        md = read_model_description(str(fmu), validate=False)
    except Exception as exc:  # fmpy raises bare exceptions for a bad archive or XML
        raise SspError(f"{fmu}: cannot read its model description ({exc})") from None
    units = {}
    for v in md.modelVariables:
        unit = v.unit or getattr(v.declaredType, "unit", None)
        if unit:
            units[v.name] = unit
    definitions = {}
    for u in md.unitDefinitions:
        base = u.baseUnit
        exponents = {k: int(getattr(base, k)) for k in BASE_UNITS if base and getattr(base, k)}
        definitions[u.name] = Unit(u.name, exponents, float(base.factor) if base else 1.0,
                                   float(base.offset) if base else 0.0)
    return units, definitions


def with_fmu_units(system: SystemDescription,
                   fmus: Mapping[str, str | Path]) -> SystemDescription:
    """``system`` with the units of every component's connectors and parameters, read from
    its FMU (``fmus``: component name -> FMU file)."""
    components, definitions = [], {}
    for component in system.components:
        units, known = fmu_units(fmus[component.name])
        names = [n for n, _ in component.connectors] + list(component.parameters)
        mine = {n: units[n] for n in names if n in units}
        for unit in mine.values():
            if unit not in known:
                raise SspError(f"{fmus[component.name]}: the unit {unit!r} is not defined")
            if definitions.setdefault(unit, known[unit]) != known[unit]:
                raise SspError(f"the FMUs define the unit {unit!r} differently")
        components.append(dataclasses.replace(component, units=mine))
    return dataclasses.replace(system, components=tuple(components),
                               units=tuple(definitions.values()))


def write_turn_ssp(out: str | Path, plant_fmu: str | Path, controller_fmu: str | Path,
                   config: TurnConfig = TurnConfig()) -> Path:
    """Write the turn's SSP archive with both FMUs under ``resources/``, the units theirs."""
    system = with_fmu_units(turn_system(config), {"plant": plant_fmu, "controller": controller_fmu})
    return write_ssp(out, system, {PLANT_SOURCE: plant_fmu, CONTROLLER_SOURCE: controller_fmu})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="write the turn's SSP archive")
    parser.add_argument("--plant", type=Path, required=True)
    parser.add_argument("--controller", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    before = args.out.read_bytes() if args.out.exists() else None
    write_turn_ssp(args.out, args.plant, args.controller)
    if args.out.read_bytes() != before:
        print(f"[build] wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
