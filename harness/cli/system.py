"""Command ``system``: run an SSP system (by default the turn's, ``SleighTurn.ssp``, packaged
with the harness) with a master."""
from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path
from typing import Any

from .. import defaults
from ..errors import OutputError
from ..fileio import atomic_paths
from ..validation import finite_json, finite_or_none
from .main import add_json_option, positive_float, positive_int

TURN_KEYS = ("heading_before_turn", "heading_final", "settling_time", "vnet",
             "peak_integral_torque")


def _output_files(out: Path, master: str) -> list[Path]:
    """What ``--out DIR`` receives for ``master``."""
    if master == "all":
        return [out / "system-all.json"]
    return [out / f"system-{master}.csv", out / f"system-{master}.json"]


def _refuse_existing(out: Path, master: str, overwrite: bool) -> None:
    """Before any work: an earlier result in ``out`` is kept unless ``--overwrite``."""
    if overwrite:
        return
    for path in _output_files(out, master):
        if path.exists():
            raise OutputError(f"{path} exists (an earlier run): pass --overwrite to replace it")


def _commit(out: Path, contents: dict[Path, str]) -> None:
    """Write ``contents`` (path -> text) into ``out`` as one set, through temporaries."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        paths = list(contents)
        with atomic_paths(paths) as temporaries:
            for temporary, path in zip(temporaries, paths):
                temporary.write_text(contents[path], newline="" if path.suffix == ".csv" else None)
    except OSError as exc:
        raise OutputError(f"cannot write to {out}: {exc.strerror}") from None


def _write(out: Path, run, result: dict[str, Any]) -> None:
    names = sorted(run.signals)
    table = io.StringIO(newline="")
    writer = csv.writer(table)
    writer.writerow([defaults.TIME_COLUMN] + names)
    for k, t in enumerate(run.time):
        writer.writerow([repr(float(t))] + [repr(float(run.signals[n][k])) for n in names])
    csv_path, json_path = _output_files(out, run.master)
    _commit(out, {csv_path: table.getvalue(),
                  json_path: json.dumps(finite_json(result), allow_nan=False) + "\n"})


def _system(args: argparse.Namespace) -> dict[str, Any]:
    from ..system.compare import compare_masters
    from ..simulation.metrics import RUN_METRIC_KEYS
    from ..system.masters import run_fmpy, run_harness, run_libcosim, system_metrics, turn_metrics
    from ..system.turn import default_ssp_path

    if args.ssp is None:
        args.ssp = default_ssp_path()
    if args.out is not None:
        _refuse_existing(args.out, args.master, args.overwrite)
    if args.master == "all":
        result = compare_masters(args.ssp, repeats=args.repeats)
        for master, reason in result.get("skipped", {}).items():
            sys.stderr.write(f"sleigh system: note: {master} skipped: {reason}\n")
        if args.out is not None:
            _commit(args.out, {_output_files(args.out, "all")[0]:
                               json.dumps(finite_json(result), allow_nan=False) + "\n"})
        return result
    if args.master == "harness":
        run = run_harness(args.ssp, step=args.step, derivatives=not args.no_derivatives,
                          exchange=args.exchange)
    elif args.master == "libcosim":
        run = run_libcosim(args.ssp, step=args.step)
    else:
        run = run_fmpy(args.ssp, step=args.step)
    metrics = turn_metrics(run)
    # The metric keys of `sleigh run --json` (the one metrics function), then the run's own.
    result: dict[str, Any] = dict(system_metrics(run))
    result.update({"master": run.master, "exchange": run.exchange,
                   "derivatives": run.derivatives, "steps": run.steps,
                   "us_per_step": run.seconds_per_step * 1e6})
    result.update({key: finite_or_none(metrics[key]) for key in TURN_KEYS})
    assert tuple(result)[:len(RUN_METRIC_KEYS)] == RUN_METRIC_KEYS
    if args.out is not None:
        _write(args.out, run, result)
    return result


def _system_text(result: dict[str, Any]) -> str:
    if "runs" in result:
        lines = [f"{'master':<10} {'exchange':<13} {'deriv':<6} {'us/step':>9} "
                 f"{'settling s':>11} {'final rad':>12}"]
        for row in result["runs"]:
            lines.append(f"{row['master']:<10} {row['exchange']:<13} {str(row['derivatives']):<6} "
                         f"{row['us_per_step']:>9.2f} {row['settling_time']:>11.5f} "
                         f"{row['heading_final']:>12.9f}")
        lines.append(f"{'python':<10} {'(sleigh turn)':<13} {'True':<6} "
                     f"{result['python_loop']['us_per_step']:>9.2f}")
        lines.append(f"(cost per communication step: median of {result['repeats']} interleaved "
                     "rounds)")
        lines += [f"max |d theta_mean| {key}: {value:.3g} rad"
                  for key, value in result["agreements"].items()]
        return "\n".join(lines)
    return "\n".join(f"{key:<22}{value}" for key, value in result.items())


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("system", help="run an SSP system (the turn as two FMUs) with a master")
    p.add_argument("--ssp", type=Path, default=None,
                   help="the SSP archive (default: the turn's, SleighTurn.ssp, packaged with "
                        "the harness)")
    p.add_argument("--master", choices=("harness", "libcosim", "fmpy", "all"), default="harness",
                   help="who steps the FMUs (all: every master side by side, with costs)")
    p.add_argument("--exchange", choices=("gauss-seidel", "jacobi"), default="gauss-seidel",
                   help="the harness master's exchange order (libcosim and fmpy: jacobi)")
    p.add_argument("--no-derivatives", action="store_true",
                   help="harness master: do not pass the controller's output derivatives")
    p.add_argument("--repeats", type=positive_int, default=3,
                   help="--master all: rounds of every master (the cost is the median)")
    p.add_argument("--step", type=positive_float, default=None,
                   help="communication step, s (default: the archive's)")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="write the sampled signals (CSV) and the metrics (JSON) here")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an earlier result of the same master in --out")
    add_json_option(p)
    p.set_defaults(handler=_system, text=_system_text)
