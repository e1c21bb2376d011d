"""Commands ``regression`` and ``bench``: output regression and timings."""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from .. import defaults
from ..validation import finite_or_none
from .main import add_fmu_option, add_json_option, capped_int, emit


def _regression(args: argparse.Namespace) -> dict[str, Any] | None:
    from ..regression import REGRESSION_SCENARIOS, RegressionReport, check_references, \
        update_references
    from ..regression.scenarios import check_scenario, scenario_files, update_scenario, \
        with_references

    from ..regression.report import REPORT_INDEX, refuse_existing, write_html_report, write_junit

    directory = Path(args.dir) if args.dir is not None else None
    if args.update and (args.report is not None or args.junit is not None):
        from ..errors import InputError

        raise InputError("--report and --junit report a comparison; they do not go with --update")
    # Refused before any work: an existing page or XML file without --overwrite.
    if args.report is not None:
        refuse_existing(Path(args.report) / REPORT_INDEX, args.overwrite, "--report")
    if args.junit is not None:
        refuse_existing(Path(args.junit), args.overwrite, "--junit")
    files = with_references(scenario_files(Path(args.scenarios)))
    if args.scenario is None:
        packaged, chosen_files = None, files
    else:
        from ..scenarios.spec import load_scenario

        by_name = {load_scenario(p).name: p for p in files}
        unknown = [n for n in args.scenario if n not in REGRESSION_SCENARIOS and n not in by_name]
        if unknown:
            from ..errors import RegressionError

            known = ", ".join(list(REGRESSION_SCENARIOS) + list(by_name))
            raise RegressionError(f"unknown scenario(s) {', '.join(unknown)} (known: {known})")
        packaged = [n for n in args.scenario if n in REGRESSION_SCENARIOS]
        chosen_files = [by_name[n] for n in args.scenario if n in by_name]
    if args.update:
        written = update_references(packaged, directory, args.fmu) if packaged != [] else []
        written += [update_scenario(p, args.fmu) for p in chosen_files]
        return {"updated": [str(p) for p in written]}
    report = check_references(packaged, directory, args.fmu) if packaged != [] else RegressionReport(())
    report = RegressionReport(report.comparisons
                              + tuple(check_scenario(p, args.fmu) for p in chosen_files))
    result = {
        "passed": report.passed,
        "scenarios": {c.scenario: {"passed": c.passed,
                                     "worst_ratio": {k: finite_or_none(v)
                                                     for k, v in c.worst_ratio.items()}}
                      for c in report.comparisons},
        "failures": report.messages(),
    }
    if args.report is not None:
        result["report"] = str(write_html_report(report, Path(args.report), args.overwrite))
    if args.junit is not None:
        result["junit"] = str(write_junit(report, Path(args.junit), args.overwrite))
    if report.passed:
        return result
    emit(result, args.json, _regression_text)
    for message in report.messages():
        sys.stderr.write(f"sleigh regression: FAIL {message}\n")
    raise SystemExit(1)


def _regression_text(result: dict[str, Any]) -> str:
    if "updated" in result:
        return "\n".join(f"wrote {path}" for path in result["updated"])
    lines = []
    for name, entry in result["scenarios"].items():
        ratios = {k: math.inf if v is None else v for k, v in entry["worst_ratio"].items()}
        worst = max(ratios.items(), key=lambda kv: kv[1], default=("-", 0.0))
        status = "ok  " if entry["passed"] else "FAIL"
        if worst[1] == 0.0:  # nothing differs: no signal is "worst"
            lines.append(f"{status} {name:<22} every signal equals its reference exactly")
        else:
            lines.append(f"{status} {name:<22} worst signal {worst[0]} at {worst[1]:.2g}x its band")
    for key in ("report", "junit"):
        if key in result:
            lines.append(f"wrote {result[key]}")
    return "\n".join(lines)


def _bench(args: argparse.Namespace) -> dict[str, Any]:
    from ..bench import BenchConfig, run_benchmarks

    scaling: tuple[int, ...] = ()
    if args.scaling is not None:
        scaling = tuple(n for n in defaults.BENCH_SCALING_COUNTS if n <= args.scaling)
        if not scaling:
            from ..errors import InputError

            raise InputError(f"--scaling {args.scaling} is below the smallest sweep "
                             f"({min(defaults.BENCH_SCALING_COUNTS)} points)")
    from ..sweeps.spec import parse_spec

    if args.sweep and args.no_sweep:
        from ..errors import InputError

        raise InputError("--sweep (the sweep alone) and --no-sweep (no sweep) exclude each other")
    return run_benchmarks(BenchConfig(repeats=args.repeats, sweep=not args.no_sweep,
                                      shooting=not args.no_sweep, fmu_path=args.fmu,
                                      scaling_counts=scaling,
                                      sweep_amplitudes=parse_spec(args.sweep_amplitude,
                                                                  "--sweep-amplitude SPEC"),
                                      sweep_omegas=parse_spec(args.sweep_omega,
                                                              "--sweep-omega SPEC"),
                                      sweep_repeats=args.sweep_repeats, only_sweep=args.sweep))


def _bench_text(result: dict[str, Any]) -> str:
    from ..bench import format_table

    return format_table(result)


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("regression", help="compare outputs with the committed references (harness/data/regression)")
    p.add_argument("--update", action="store_true", help="rewrite the reference CSVs")
    p.add_argument("--scenario", action="append", default=None,
                   help="only this scenario, packaged or a scenario file's name (repeatable)")
    p.add_argument("--dir", default=None, help="reference directory (default: the packaged references)")
    p.add_argument("--scenarios", default=defaults.SCENARIO_DIRECTORY, metavar="DIR",
                   help="also check every scenario file in DIR with a [regression] reference "
                        "(none if DIR does not exist)")
    p.add_argument("--report", default=None, metavar="DIR",
                   help="write DIR/index.html: every failing signal against its funnel "
                        "(reference, actual, abs + rel |reference|), a PNG each")
    p.add_argument("--junit", default=None, metavar="FILE",
                   help="write JUnit XML: one testsuite, a testcase per scenario and signal")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing --report page or --junit file")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_regression, text=_regression_text)

    p = sub.add_parser("bench", help="FMU vs pure-Python closed loop; harness cost per step")
    p.add_argument("--repeats", type=capped_int(defaults.MAX_BENCH_REPEATS), default=defaults.BENCH_REPEATS, help="timed runs (median)")
    p.add_argument("--no-sweep", action="store_true",
                   help="skip the Fig. 9 sweep benchmark and the shooting against C")
    p.add_argument("--sweep", action="store_true",
                   help="only the whole sweep grid: the harness's run_sweep on 1 and 2 workers "
                        "against the C floor (best shooting algorithm), per point")
    p.add_argument("--sweep-amplitude", default=defaults.BENCH_SWEEP_AMPLITUDE, metavar="SPEC",
                   help="A values of the sweep bench, N m (default: Fig. 9's %(default)s)")
    p.add_argument("--sweep-omega", default=defaults.BENCH_SWEEP_OMEGA, metavar="SPEC",
                   help="Omega values of the sweep bench, rad/s (default: Fig. 9's %(default)s)")
    p.add_argument("--sweep-repeats", type=capped_int(defaults.MAX_BENCH_REPEATS, 2),
                   default=defaults.BENCH_SWEEP_REPEATS,
                   help="interleaved timed runs of the sweep bench (median), >= 2")
    p.add_argument("--scaling", type=capped_int(defaults.MAX_GRID_POINTS), default=None,
                   metavar="MAX_POINTS", nargs="?", const=max(defaults.BENCH_SCALING_COUNTS),
                   help="also time sweeps of 1k, 10k, 100k points (those <= MAX_POINTS; "
                        "minutes) and Dask on 2 workers")
    add_fmu_option(p)
    add_json_option(p)
    p.set_defaults(handler=_bench, text=_bench_text)
