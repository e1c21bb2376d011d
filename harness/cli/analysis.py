"""Commands ``hb`` and ``feedforward``: the paper's Sections 4 and 5."""
from __future__ import annotations

import argparse
import sys
from typing import Any

from .. import defaults
from .main import add_fmu_option, add_json_option, capped_int, finite_float, positive_float


def _hb(args: argparse.Namespace) -> dict[str, Any]:
    from ..analysis.harmonic_balance import energy_balance, solve_harmonic_balance

    sol = solve_harmonic_balance(args.amplitude, args.omega, harmonics=args.harmonics)
    result: dict[str, Any] = {
        "u_c": sol.u_c, "A_u": sol.A_u, "B_u": sol.B_u, "A_w": sol.A_w, "B_w": sol.B_w,
        "iterations": sol.iterations, "residual": sol.residual,
        "energy_balance": energy_balance(sol),
    }
    if args.harmonics > 1:
        result["u_harmonics"] = sol.u_harmonics.tolist()
        result["omega_harmonics"] = sol.omega_harmonics.tolist()
    return result


def _feedforward(args: argparse.Namespace) -> dict[str, Any]:
    from ..analysis.exact_feedforward import (solve_exact_feedforward, truncation_estimate,
                                              truncation_warning)
    from ..analysis.feedforward import solve_feedforward
    from ..fmu.plant import open_plant

    sign = -1 if args.sign == "negative" else 1
    with open_plant(args.fmu) as plant:
        if args.exact:
            exact = solve_exact_feedforward(args.vnet, args.omega, harmonics=args.harmonics,
                                            sign=sign, plant=plant)
            sol, estimate, cycle = exact.hb, exact.truncation_estimate, exact.cycle
            amplitude = exact.amplitude
        else:
            sol = solve_feedforward(args.vnet, args.omega, harmonics=args.harmonics, sign=sign)
            estimate, cycle = truncation_estimate(sol, plant)
            amplitude = sol.amplitude
    warning = truncation_warning(estimate, sol.vnet, args.harmonics, sol.amplitude,
                                 "" if args.exact else "use --exact")
    if warning is not None:
        sys.stderr.write(f"sleigh feedforward: warning: {warning}\n")
    return {
        "A": amplitude, "u_c": sol.u_c, "A_u": sol.A_u, "B_u": sol.B_u, "A_w": sol.A_w,
        "B_w": sol.B_w, "iterations": sol.iterations, "vnet_predicted": sol.vnet_predicted,
        "vnet_simulated": cycle.vnet, "error": abs(sol.vnet_predicted - cycle.vnet),
        "exact": bool(args.exact), "A_hb": sol.amplitude,
        "vnet_signed_predicted": sol.vnet_signed_predicted,
        "truncation_estimate": estimate,
    }


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("hb", help="harmonic-balance limit cycle (paper Section 4, eqs. (16))")
    p.add_argument("--amplitude", type=finite_float, required=True, help="A, N m")
    p.add_argument("--omega", type=positive_float, required=True, help="Omega, rad/s")
    p.add_argument("--harmonics", type=capped_int(defaults.MAX_HARMONICS), default=defaults.HARMONICS, help="K harmonic pairs")
    add_json_option(p)
    p.set_defaults(handler=_hb)

    p = sub.add_parser("feedforward", help="forcing amplitude for a target v_net (Section 5)")
    p.add_argument("--vnet", type=positive_float, required=True, help="target v_net, m/s")
    p.add_argument("--omega", type=positive_float, required=True, help="Omega, rad/s")
    p.add_argument("--harmonics", type=capped_int(defaults.MAX_HARMONICS), default=defaults.HARMONICS, help="K harmonic pairs")
    p.add_argument("--sign", choices=("negative", "positive"), default="negative",
                   help="sign of A (a choice of phase, same speed; the paper's is negative)")
    p.add_argument("--exact", action="store_true",
                   help="refine A by shooting until the exact limit cycle's |v_net| is the "
                        "target to 1e-9 m/s (A_hb and u_c ... B_w stay the HB's)")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_feedforward)
