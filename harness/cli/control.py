"""Command ``turn``: the paper's integral heading control (Section 6.2)."""
from __future__ import annotations

import argparse
from typing import Any

from .. import defaults
from ..validation import finite_or_none
from .main import add_fmu_option, add_json_option, non_negative_float, positive_float

TURN_KEYS = ("heading_before_turn", "heading_final", "settling_time", "vnet",
             "peak_integral_torque")


def _turn(args: argparse.Namespace) -> dict[str, Any]:
    from ..simulation.turn import TurnConfig, run_turn

    config = TurnConfig(ki=args.ki, turn_time=args.turn_time, duration=args.duration,
                        step=args.step, fmu_path=args.fmu)
    run = run_turn(config, engine=args.engine)
    summary = run.summary()
    # The JSON keeps exactly the summary keys; the text says which engine ran.
    args.text = lambda result: _turn_text(result) + "\n" + ENGINE_LINES[run.engine]
    return {key: finite_or_none(summary[key]) for key in TURN_KEYS}


ENGINE_LINES = {
    "native": "engine                               native (controller FMU + native master)",
    "python": "engine                               python (Python controllers, run_closed_loop)"}


def _turn_text(result: dict[str, Any]) -> str:
    def show(value: float | None, unit: str, digits: int = 6) -> str:
        return "not settled" if value is None else f"{value:.{digits}g} {unit}"

    return "\n".join([
        f"period-mean heading before the turn  {show(result['heading_before_turn'], 'rad')}",
        f"period-mean heading at the end       {show(result['heading_final'], 'rad')}",
        f"settling time after the turn (2 %)   {show(result['settling_time'], 's', 5)}",
        f"v_net over the last period           {show(result['vnet'], 'm/s')}",
        f"peak |T_I|                           {show(result['peak_integral_torque'], 'N m')}",
    ])


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("turn", help="integral heading control: the turn of Section 6.2 (Fig. 7)")
    p.add_argument("--ki", type=non_negative_float, default=defaults.KI, help="K_I, N m/(rad s)")
    p.add_argument("--turn-time", type=non_negative_float, default=defaults.TURN_TIME,
                   help="time theta_r switches from 0 to pi/2, s")
    p.add_argument("--duration", type=positive_float, default=defaults.TURN_DURATION,
                   help=f"end time, s (duration / step at most {defaults.MAX_LOOP_STEPS} steps)")
    p.add_argument("--step", type=positive_float, default=defaults.COMMUNICATION_STEP, help="communication step, s")
    p.add_argument("--engine", choices=defaults.TURN_ENGINES, default=None,
                   help="closed loop: native (the controller FMU and the plant stepped by the "
                        "native master in C) or python (the Python controllers); default "
                        "native when it is available")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_turn, text=_turn_text)
