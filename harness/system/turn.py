"""The paper's turn (Section 6.2) as an SSP system: the plant FMU, the controller FMU, the
three connections and the turn's parameters (:func:`turn_system`), written to
``dist/SleighTurn.ssp`` by ``build.sh`` (``python -m harness.system.turn``).

The feedforward amplitude is computed here (harmonic balance (16)+(23) for ``vnet``, or
``TurnConfig.amplitude``) and written into the controller's parameter values: the
controller FMU itself knows no physics.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..fmu.plant import Tolerances
from ..parameters import SleighParameters
from ..simulation.turn import TurnConfig
from .ssp import (CONTROLLER_CONNECTORS, PLANT_CONNECTORS, Component, Connection,
                  SystemDescription, write_ssp)

__all__ = ["turn_system", "write_turn_ssp", "PLANT_SOURCE", "CONTROLLER_SOURCE",
           "LAW_INTEGRAL"]

PLANT_SOURCE = "resources/ChaplyginSleigh.fmu"
CONTROLLER_SOURCE = "resources/SleighController.fmu"
LAW_INTEGRAL = 1


def turn_system(config: TurnConfig = TurnConfig(),
                params: SleighParameters = SleighParameters(),
                tolerances: Tolerances = Tolerances()) -> SystemDescription:
    """The SSP system of the turn ``config`` (from rest, the plant's built-in forcing 0)."""
    plant = Component("plant", PLANT_SOURCE, PLANT_CONNECTORS, {
        "m": params.mass, "I": params.inertia, "I_r": params.rotor_inertia,
        "b": params.wheel_offset, "c": params.damping,
        "forcing_amplitude": 0.0, "rel_tol": tolerances.rel_tol, "abs_tol": tolerances.abs_tol})
    controller = Component("controller", CONTROLLER_SOURCE, CONTROLLER_CONNECTORS, {
        "forcing_amplitude": config.resolved_amplitude(),
        "forcing_frequency": config.forcing_frequency, "forcing_phase": 0.0,
        "law": LAW_INTEGRAL, "ki": config.ki,
        "turn_time": config.turn_time, "heading_before": config.heading_before,
        "heading_after": config.heading_after, "communication_step": config.step})
    connections = (Connection("plant", "theta", "controller", "theta"),
                   Connection("plant", "omega", "controller", "omega"),
                   Connection("controller", "tau", "plant", "tau"))
    return SystemDescription("SleighTurn", (plant, controller), connections, 0.0,
                             config.duration, config.step)


def write_turn_ssp(out: str | Path, plant_fmu: str | Path, controller_fmu: str | Path,
                   config: TurnConfig = TurnConfig()) -> Path:
    """Write the turn's SSP archive with both FMUs under ``resources/``."""
    return write_ssp(out, turn_system(config), {PLANT_SOURCE: plant_fmu,
                                                CONTROLLER_SOURCE: controller_fmu})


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
