"""Commands ``limit-cycle``, ``sweep``, ``closed-paths`` and ``paths``: the paper's Section 7.

``limit-cycle`` prints the exact limit cycle reached from rest (Newton shooting through
the FMU, :mod:`harness.limit_cycle`); its JSON keys are exactly
``u0, C_u, C_w, vnet, periods, converged, multipliers, hb_error`` (``multipliers`` as
``[[re, im], ...]``; NaN measures of a failed shooting as null: the result is printed and
the exit status is 2, with one line on standard error); ``--details`` adds the
signed v_net, the largest multiplier's modulus, the residual, the initial state, the
mean heading, the Newton iterations and the wall time.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from .. import defaults
from ..validation import finite_or_none
from .main import (ExitStatus, add_fmu_option, add_json_option, capped_int, finite_float, positive_float,
                   timeout_float)


def _limit_cycle(args: argparse.Namespace) -> dict[str, Any]:
    from ..analysis.limit_cycle import find_limit_cycle

    start = time.perf_counter()
    cycle = find_limit_cycle(args.amplitude, args.omega, fmu_path=args.fmu,
                             transient_periods=args.transient_periods,
                             samples_per_period=args.samples)
    elapsed = time.perf_counter() - start
    result: dict[str, Any] = {
        "u0": finite_or_none(cycle.u0), "C_u": finite_or_none(cycle.C_u),
        "C_w": finite_or_none(cycle.C_w), "vnet": finite_or_none(cycle.vnet),
        "periods": cycle.periods, "converged": cycle.converged,
        "multipliers": cycle.multipliers_json, "hb_error": finite_or_none(cycle.hb_error),
    }
    if args.details:
        result = result | {
            "vnet_signed": finite_or_none(cycle.vnet_signed),
            "max_multiplier": finite_or_none(cycle.max_multiplier),
            "residual": finite_or_none(cycle.residual),
            "initial_state": [finite_or_none(v) for v in cycle.initial_state],
            "mean_heading": finite_or_none(cycle.mean_heading),
            "newton_iterations": cycle.newton_iterations, "time_s": elapsed,
        }
    if not cycle.converged:
        # The result is still printed (NaN measures as null); the exit status says it failed.
        raise ExitStatus(f"the limit cycle at A = {args.amplitude!r}, Omega = {args.omega!r} did "
                         f"not converge (residual {cycle.residual:.3g})", result)
    return result


def _sweep(args: argparse.Namespace) -> dict[str, Any]:
    from ..paper.plots import plot_sweep
    from ..sweeps import SweepGrid, run_sweep

    grid = SweepGrid.from_specs(args.amplitude, args.omega)
    out = Path(args.out)
    result = run_sweep(grid, out / "sweep.csv", workers=args.workers, scheduler=args.scheduler,
                       resume=args.resume, overwrite=args.overwrite, fmu_path=args.fmu,
                       scheduler_timeout=args.scheduler_timeout,
                       worker_timeout=args.worker_timeout)
    png = plot_sweep(result, out / "sweep.png")
    summary = result.summary()
    summary["plots"] = [] if png is None else [str(png)]
    return summary


def _closed_paths(args: argparse.Namespace) -> dict[str, Any]:
    from ..sweeps import closed_path_amplitudes

    amplitudes = closed_path_amplitudes(args.omega, args.max_amplitude, fmu_path=args.fmu,
                                        grid_points=args.grid_points)
    return {"amplitudes": list(amplitudes)}


def _paths(args: argparse.Namespace) -> dict[str, Any]:
    from ..paper.figures import figure_11, figure_12
    from ..sweeps import parse_spec

    amplitudes = parse_spec(args.amplitude, "amplitude SPEC")
    out = Path(args.out)
    steady = figure_11(out, amplitudes, args.omega, periods=args.periods, fmu_path=args.fmu,
                       png_name="paths.png", csv_name="paths.csv")
    closed = figure_12(out, args.omega, args.max_amplitude, fmu_path=args.fmu,
                       png_name="closed_paths.png", csv_name="closed_paths.csv")
    return {"paths_png": steady["png"], "paths_csv": steady["csv"],
            "vnet_signed": {k.split("=", 1)[1]: v for k, v in steady.items()
                            if k.startswith("vnet_signed_A=")},
            "closed_path_amplitudes": closed["amplitudes"],
            "closed_paths_png": closed["png"] if closed["amplitudes"] else None,
            "closed_paths_csv": closed["csv"]}


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("limit-cycle",
                       help="exact limit cycle reached from rest (Newton shooting through the FMU)")
    p.add_argument("--amplitude", type=finite_float, required=True, help="A, N m")
    p.add_argument("--omega", type=positive_float, required=True, help="Omega, rad/s")
    p.add_argument("--transient-periods", type=capped_int(defaults.MAX_TRANSIENT_PERIODS),
                   default=defaults.TRANSIENT_PERIODS,
                   help="periods from rest before Newton")
    p.add_argument("--details", action="store_true",
                   help="also print the signed v_net, residual, initial state and timing")
    p.add_argument("--samples", type=capped_int(defaults.MAX_SAMPLES_PER_PERIOD, 8),
                   default=defaults.SAMPLES_PER_PERIOD,
                   help="samples of the measured period")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_limit_cycle)

    p = sub.add_parser("sweep", help="u_0 and signed v_net over an A x Omega grid (Figs. 9-10)")
    p.add_argument("--amplitude", required=True, metavar="SPEC",
                   help="A values, N m: LO:HI:N (N evenly spaced) or a comma list")
    p.add_argument("--omega", required=True, metavar="SPEC",
                   help="Omega values, rad/s (> 0): LO:HI:N or a comma list")
    p.add_argument("--out", required=True, metavar="DIR", help="writes DIR/sweep.csv and DIR/sweep.png")
    p.add_argument("--workers", type=capped_int(defaults.MAX_WORKERS), default=None,
                   help="local processes (default: all cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a Dask distributed cluster, e.g. tcp://HOST:PORT")
    p.add_argument("--scheduler-timeout", type=timeout_float, default=defaults.SCHEDULER_TIMEOUT,
                   help="seconds to wait for the scheduler")
    p.add_argument("--worker-timeout", type=timeout_float, default=defaults.WORKER_TIMEOUT,
                   help="seconds a Dask sweep waits while the cluster has no worker, then "
                        "saves the finished rows and exits 2")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--resume", action="store_true",
                      help="keep the rows already in DIR/sweep.csv (same FMU, parameters, "
                           "tolerances and grid, checked); compute only the missing points")
    mode.add_argument("--overwrite", action="store_true",
                      help="replace an existing DIR/sweep.csv (only when this run ends)")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_sweep)

    p = sub.add_parser("closed-paths", help="amplitudes where the signed v_net vanishes (Fig. 12)")
    p.add_argument("--omega", type=positive_float, required=True, help="Omega, rad/s")
    p.add_argument("--max-amplitude", type=positive_float, default=defaults.CLOSED_PATH_MAX_AMPLITUDE,
                   help="search A in [max / N, max], N m (N: --grid-points)")
    p.add_argument("--grid-points", type=capped_int(defaults.MAX_CLOSED_PATH_GRID, 2), default=None,
                   help="the search starts at A = max / N (default N: one per N m, at least 40); "
                        "the branch is continued from there")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_closed_paths)

    p = sub.add_parser("paths", help="steady paths after 4T (Fig. 11) and closed paths (Fig. 12)")
    p.add_argument("--omega", type=positive_float, required=True, help="Omega, rad/s")
    p.add_argument("--amplitude", required=True, metavar="SPEC",
                   help="A values, N m: a comma list or LO:HI:N")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="writes DIR/paths.{png,csv} and DIR/closed_paths.{png,csv}")
    p.add_argument("--periods", type=capped_int(defaults.MAX_PATH_PERIODS), default=defaults.PATH_PERIODS,
                   help="periods shown after the 4T transient")
    p.add_argument("--max-amplitude", type=positive_float, default=defaults.CLOSED_PATH_MAX_AMPLITUDE,
                   help="closed paths searched in (0, max], N m")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_paths)
