"""A scenario as an SSP 1.0 archive (``sleigh run FILE --ssp OUT.ssp``): the plant FMU with
the ``[plant]`` parameters, the controller FMU with every law parameter and the feedforward
amplitude solved on the ``[model]``, the connections (with the FMUs' units on every
connector) and the duration and step.  Any FMI importer that reads SSP (libcosim, fmpy's
SSP runner, ``sleigh system --ssp``) then runs the scenario without the harness.

What the controller FMU builds in (``fmu/src/controller/controller_parameters.h``): the laws
``none``, ``integral`` (25)-(26) and ``pd``, the torque limit, a reference schedule of up to
``schedule_count`` steps, waypoints (where the controller FMU has them), the speed loop and
the torque noise.  A scenario that needs anything else (a ``"module:Class"`` law, a
``[path]`` or ``[plan]`` follower) is refused with a one-line :class:`ScenarioError`, and so
is one whose schedule or waypoints exceed the controller FMU's declared maximum, or that sets
a parameter the given controller FMU does not declare.

Every value bound here is the one the Python engine uses for the same scenario
(:func:`harness.scenarios.run.prepare`); the test suite runs the archive and compares.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

from ..errors import ScenarioError, SspError
from ..fmu.plant import Tolerances
from ..system.ssp import Component, Connection, SystemDescription, write_ssp
from .run import ScenarioSetup
from .spec import LAWS

__all__ = ["controller_parameters", "scenario_system", "write_scenario_ssp", "PLANT_SOURCE", "CONTROLLER_SOURCE"]

PLANT_SOURCE = "resources/ChaplyginSleigh.fmu"
CONTROLLER_SOURCE = "resources/SleighController.fmu"

#: Controller outputs made connectors when the FMU has them (Real ones: the SSD writes every
#: connector as ssc:Real, so the Integer ``waypoints_reached`` is not among them).
CONTROLLER_OUTPUTS = ("tau", "theta_mean", "heading_torque", "theta_reference", "noise_torque",
                      "amplitude", "x_mean", "y_mean")


def controller_parameters(setup: ScenarioSetup) -> dict[str, float | int]:
    """The controller FMU's parameter values for ``setup`` (a prepared scenario): those of
    the C core the Python engine runs (:attr:`ControllerCore.parameters`), so both engines and
    the archive bind the same values.  An infinite ``torque_limit`` (no limit) is left at the
    FMU's default, INF, which SSV readers such as libcosim do not parse.

    Raises ScenarioError (naming the file and key) for what the controller FMU does not
    build in."""
    from ..control.core import ControllerCore

    scenario = setup.scenario
    heading = scenario.heading

    def refuse(key: str, problem: str) -> ScenarioError:
        return ScenarioError(f"{scenario.file}: {key}: {problem}; the controller FMU builds "
                             "in only the laws none, integral and pd (run it with sleigh run)")

    if scenario.plan is not None or setup.plan is not None:
        raise refuse("plan", "a planned path is followed by the harness's path follower")
    if scenario.reference_path is not None:
        raise refuse("path", "a reference path is followed by the harness's path follower")
    if heading.law not in LAWS or not isinstance(setup.feedforward, ControllerCore):
        raise refuse("heading.law", f"{heading.law!r} is a Python law")
    values = setup.feedforward.parameters
    if not math.isfinite(values.get("torque_limit", 0.0)):
        del values["torque_limit"]
    return values


def _declared(fmu: Path) -> tuple[dict[str, str], dict[str, tuple[float | None, float | None]]]:
    """(name -> causality, name -> (min, max)) of ``fmu``'s model variables."""
    from fmpy import read_model_description

    try:
        md = read_model_description(str(fmu), validate=False)
    except Exception as exc:  # fmpy raises bare exceptions for a bad archive or XML
        raise SspError(f"{fmu}: cannot read its model description ({exc})") from None
    causality = {v.name: v.causality for v in md.modelVariables}
    bounds = {v.name: (None if v.min is None else float(v.min),
                       None if v.max is None else float(v.max)) for v in md.modelVariables}
    return causality, bounds


def scenario_system(setup: ScenarioSetup, plant_fmu: str | Path,
                    controller_fmu: str | Path) -> SystemDescription:
    """The SSP system of ``setup``, its parameters checked against the controller FMU's
    declared variables and bounds (a count above the FMU's ``max`` is refused here, not by
    the importer)."""
    scenario = setup.scenario
    values = controller_parameters(setup)
    controller_causality, bounds = _declared(Path(controller_fmu))
    plant_causality, _ = _declared(Path(plant_fmu))
    for name, value in values.items():
        if controller_causality.get(name) != "parameter":
            key = "heading.waypoints" if name.startswith("waypoint") else (
                "heading.reference" if name.startswith("schedule") else name)
            raise ScenarioError(f"{scenario.file}: {key}: the controller FMU {controller_fmu} has "
                                f"no parameter {name!r} (too many entries, or an older FMU)")
        low, high = bounds.get(name, (None, None))
        if isinstance(value, int) and ((low is not None and value < low)
                                       or (high is not None and value > high)):
            raise ScenarioError(f"{scenario.file}: {name} = {value} is outside the controller "
                                f"FMU's range {low:g} .. {high:g}")
    tolerances = Tolerances()
    plant = Component("plant", PLANT_SOURCE, _connectors(plant_causality), {
        **scenario.plant.fmu_values(), "forcing_amplitude": 0.0,
        "rel_tol": tolerances.rel_tol, "abs_tol": tolerances.abs_tol})
    controller = Component("controller", CONTROLLER_SOURCE,
                           _connectors(controller_causality, CONTROLLER_OUTPUTS), values)
    plant_outputs = {n for n, kind in plant.connectors if kind == "output"}
    connections = [Connection("plant", name, "controller", name)
                   for name, kind in controller.connectors
                   if kind == "input" and name in plant_outputs]
    missing = [n for n, kind in controller.connectors if kind == "input" and n not in plant_outputs]
    if missing:
        raise SspError(f"the plant FMU {plant_fmu} has no output {missing[0]!r} that the "
                       "controller FMU needs")
    connections.append(Connection("controller", "tau", "plant", "tau"))
    return SystemDescription(scenario.name, (plant, controller), tuple(connections), 0.0,
                             scenario.duration, scenario.step)


def _connectors(causality: Mapping[str, str],
                outputs: tuple[str, ...] | None = None) -> tuple[tuple[str, str], ...]:
    """Every input, and the outputs (all, or those of ``outputs`` the FMU has)."""
    inputs = [(n, "input") for n, c in causality.items() if c == "input"]
    if outputs is None:
        shown = [(n, "output") for n, c in causality.items() if c == "output"]
    else:
        shown = [(n, "output") for n in outputs if causality.get(n) == "output"]
    return tuple(inputs + shown)


def write_scenario_ssp(out: str | Path, setup: ScenarioSetup, plant_fmu: str | Path,
                       controller_fmu: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``setup`` as the SSP archive ``out`` (both FMUs under ``resources/``, the units
    theirs), atomically; an existing ``out`` is refused unless ``overwrite``."""
    from ..system.turn import with_fmu_units

    out = Path(out)
    if out.exists() and not overwrite:
        raise ScenarioError(f"{out} exists; pass --overwrite to replace it")
    if out.exists() and not out.is_file():
        raise ScenarioError(f"{out} exists and is not a file")
    system = with_fmu_units(scenario_system(setup, plant_fmu, controller_fmu),
                            {"plant": plant_fmu, "controller": controller_fmu})
    return write_ssp(out, system, {PLANT_SOURCE: plant_fmu, CONTROLLER_SOURCE: controller_fmu})
