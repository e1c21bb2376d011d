"""Command ``turning``: the periodic orbit under ``A sin(Omega t) + T_b`` (issue 19).

``sleigh turning --amplitude A --omega W --bias T_b`` shoots the orbit through the FMU
(:func:`harness.motion.turning_orbit`); ``--radius R`` or ``--yaw-rate w`` instead solve for
``T_b`` (:func:`harness.motion.solve_bias`, ``|T_b| <= --torque-limit``, default ``|A|``).
JSON keys: ``yaw_rate_mean`` [rad/s], ``radius`` [m] (null when straight), ``vnet`` [m/s],
``converged``, ``floquet_multipliers`` (``[[re, im], ...]``), and ``bias`` [N m],
``mean_radius`` [m], ``curvature`` [1/m], ``mean_speed`` [m/s], ``crab_angle`` [rad],
``heading_change`` [rad], ``displacement`` [m], ``initial_state``.
"""
from __future__ import annotations

import argparse
from typing import Any

from ..validation import finite_or_none
from .main import ExitStatus, add_fmu_option, add_json_option, finite_float, positive_float


def _turning(args: argparse.Namespace) -> dict[str, Any]:
    from ..errors import PathError
    from ..motion import solve_bias, turning_orbit

    if args.bias is None and args.radius is None and args.yaw_rate is None:
        raise PathError("give one of --bias, --radius and --yaw-rate")
    if args.bias is not None:
        orbit = turning_orbit(args.amplitude, args.omega, args.bias, fmu_path=args.fmu)
    else:
        limit = args.torque_limit if args.torque_limit is not None else abs(args.amplitude)
        if limit == 0.0:
            raise PathError("--torque-limit must be > 0 N m (it defaults to |A|, here 0)")
        orbit = solve_bias(args.amplitude, args.omega, radius=args.radius, yaw_rate=args.yaw_rate,
                           torque_limit=limit, fmu_path=args.fmu)
    result: dict[str, Any] = {
        "yaw_rate_mean": finite_or_none(orbit.yaw_rate_mean),
        "radius": finite_or_none(orbit.radius),
        "vnet": finite_or_none(orbit.vnet),
        "converged": orbit.converged,
        "floquet_multipliers": orbit.multipliers_json,
        "bias": orbit.bias,
        "mean_radius": finite_or_none(orbit.mean_radius),
        "curvature": finite_or_none(orbit.curvature),
        "mean_speed": finite_or_none(orbit.mean_speed),
        "crab_angle": finite_or_none(orbit.crab_angle),
        "heading_change": finite_or_none(orbit.heading_change),
        "displacement": [finite_or_none(v) for v in orbit.displacement],
        "initial_state": [finite_or_none(v) for v in orbit.initial_state],
    }
    if not orbit.converged:
        raise ExitStatus(f"the turning orbit at A = {args.amplitude!r}, Omega = {args.omega!r}, "
                         f"T_b = {orbit.bias!r} did not converge (residual {orbit.residual:.3g})",
                         result)
    return result


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("turning", help="the turning orbit under A sin(Omega t) + T_b (mean yaw "
                                       "rate, radius), or the bias T_b for a radius or yaw rate")
    p.add_argument("--amplitude", type=finite_float, required=True, help="A, N m")
    p.add_argument("--omega", type=positive_float, required=True, help="Omega, rad/s")
    target = p.add_mutually_exclusive_group()
    target.add_argument("--bias", type=finite_float, default=None, help="T_b, N m")
    target.add_argument("--radius", type=finite_float, default=None,
                        help="solve T_b for this radius, m (> 0 ccw, < 0 cw)")
    target.add_argument("--yaw-rate", type=finite_float, default=None,
                        help="solve T_b for this mean yaw rate, rad/s")
    p.add_argument("--torque-limit", type=positive_float, default=None,
                   help="|T_b| bound of --radius/--yaw-rate, N m (default |A|)")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_turning)
