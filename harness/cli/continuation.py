"""Command ``continue``: pseudo-arclength continuation of the limit cycle
(:mod:`harness.analysis.continuation`).

Its JSON keys are exactly ``points`` (the number of branch points), ``vnet_extrema``
(``[[parameter, vnet], ...]``), ``vnet_zeros`` (``[parameter, ...]``), ``folds``,
``period_doublings`` (``[parameter, ...]``) and ``max_multiplier_range`` (``[min, max]`` of
the largest |multiplier| along the branch).  ``--out DIR`` gets ``continuation.csv`` (the
branch) and ``continuation.png``; existing ones are replaced only with ``--overwrite``.
A branch that stops before ``--to`` (step floor) prints its result and exits 2.
"""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .main import ExitStatus, add_fmu_option, add_json_option, finite_float, positive_float


def _continue(args: argparse.Namespace) -> dict[str, Any]:
    from ..analysis.continuation import continue_limit_cycle, refuse_existing_branch, write_branch

    out = Path(args.out)
    if not args.overwrite:
        refuse_existing_branch(out)   # before the work, not after
    branch = continue_limit_cycle(args.parameter, args.start, args.stop, amplitude=args.amplitude,
                                  forcing_frequency=args.omega, fmu_path=args.fmu)
    write_branch(branch, out, overwrite=args.overwrite)
    result = branch.summary()
    if not branch.reached_stop:
        last = branch.points[-1].parameter
        raise ExitStatus(f"the branch stopped at {args.parameter} = {last!r} before --to "
                         f"{args.stop!r} (step floor or point cap)", result)
    return result


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("continue", help="pseudo-arclength continuation of the limit cycle "
                                        "(v_net zeros and extrema, folds, period doublings)")
    p.add_argument("--parameter", required=True, choices=("amplitude", "forcing_frequency"),
                   help="the continued parameter: A (N m) or Omega (rad/s)")
    p.add_argument("--from", dest="start", type=finite_float, required=True,
                   help="start of the parameter range (the cycle reached from rest there)")
    p.add_argument("--to", dest="stop", type=finite_float, required=True,
                   help="end of the parameter range (either side of --from, not equal)")
    p.add_argument("--amplitude", type=finite_float, default=None,
                   help="A, N m (fixed; with --parameter forcing_frequency)")
    p.add_argument("--omega", type=positive_float, default=None,
                   help="Omega, rad/s (fixed; with --parameter amplitude)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="writes DIR/continuation.csv and DIR/continuation.png")
    p.add_argument("--overwrite", action="store_true",
                   help="replace existing DIR/continuation.{csv,png}")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_continue)
