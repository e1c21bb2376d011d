"""Command ``run``: scenario files (TOML, issue 10), each run, reported and plotted."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from .. import defaults
from .main import positive_int


def _run(args: argparse.Namespace) -> None:
    from ..scenarios.batch import default_jobs, run_scenarios, stderr_progress
    from ..scenarios.output import METRIC_COLUMNS, INDEX_NAME, existing_output
    from ..scenarios.spec import load_scenario, shown_path
    from ..errors import ScenarioError

    # Validate and prepare every file before running or writing anything.
    scenarios = [load_scenario(path) for path in args.files]
    if args.fmu is not None:
        from dataclasses import replace

        scenarios = [s if s.fmu is not None else replace(s, fmu=Path(args.fmu)) for s in scenarios]
    seen: dict[str, Path] = {}
    for scenario in scenarios:
        if scenario.name in seen:
            raise ScenarioError(f"{scenario.file}: scenario.name: {scenario.name!r} is also the "
                                f"name of {shown_path(seen[scenario.name])} (outputs would collide)")
        seen[scenario.name] = scenario.path
    if args.ssp is not None:
        _export(args, scenarios)
        return
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ScenarioError(f"--out {shown_path(out)} exists and is not a folder")
    taken = None if args.overwrite else existing_output(out, list(seen))
    if taken is not None:
        raise ScenarioError(f"{shown_path(taken)} exists (an earlier run of scenario {taken.stem!r}); "
                            "pass --overwrite to replace it")
    jobs = args.jobs if args.jobs is not None else default_jobs(len(scenarios))
    runs = run_scenarios(scenarios, engine=args.engine, animate=args.animate, jobs=jobs,
                         on_warning=lambda w: sys.stderr.write(f"sleigh run: warning: {w}\n"),
                         progress=stderr_progress)
    for outputs in runs:
        outputs.commit(out)
        if args.json:
            print(outputs.line, flush=True)
        else:
            metrics = json.loads(outputs.line)
            shown = METRIC_COLUMNS + tuple(c for c in PLAN_COLUMNS if c in metrics)
            print(_text(metrics, shown), flush=True)
    index = out / INDEX_NAME
    if not args.json:
        sys.stdout.write(f"wrote {index}\n")


def _export(args: argparse.Namespace, scenarios: list) -> None:
    """``--ssp OUT.ssp``: the one scenario as an SSP archive; nothing is run."""
    from ..errors import ScenarioError
    from ..fmu.plant import default_fmu_path
    from ..native.master import default_controller_path
    from ..scenarios.export import write_scenario_ssp
    from ..scenarios.run import prepare

    if len(scenarios) != 1:
        raise ScenarioError(f"--ssp writes one scenario's archive, got {len(scenarios)} files")
    scenario = scenarios[0]
    plant = scenario.fmu if scenario.fmu is not None else default_fmu_path()
    controller = default_controller_path()
    for fmu in (plant, controller):
        if not Path(fmu).is_file():
            raise ScenarioError(f"FMU not found: {fmu} (run ./build.sh)")
    out = Path(args.ssp)
    if out.exists() and not args.overwrite:
        raise ScenarioError(f"--ssp {out} exists; pass --overwrite to replace it")
    setup = prepare(scenario)
    for warning in setup.warnings:
        sys.stderr.write(f"sleigh run: warning: {warning}\n")
    written = write_scenario_ssp(out, setup, plant, controller, overwrite=args.overwrite)
    sys.stdout.write(f"wrote {written} (run it: sleigh system --ssp {written})\n")


#: A [plan] scenario's metrics, shown after METRIC_COLUMNS in the text line.
PLAN_COLUMNS = ("arrival_time", "goal_error", "goal_heading_error", "min_clearance",
                "path_length", "planning_time")


def _text(metrics: dict[str, Any], columns) -> str:
    def show(value: Any) -> str:
        if value is None:
            return "-"
        if isinstance(value, float):
            return f"{value:.6g}"
        if isinstance(value, list):
            return "[" + ", ".join(f"{v:.5g}" for v in value) + "]"
        return str(value)

    return f"{metrics['name']}: " + ", ".join(f"{c} {show(metrics.get(c))}" for c in columns)


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run scenario files (TOML): CSV, PNG and metrics per "
                                   "scenario, and an index.html")
    p.add_argument("files", nargs="+", metavar="FILE.toml", help="scenario files (scenarios/*.toml)")
    p.add_argument("--out", default=defaults.RUN_OUT, metavar="DIR", help="output folder")
    p.add_argument("--fmu", default=None, metavar="PATH",
                   help="the FMU, FMI 2.0 or 3.0, for scenarios whose file names none (default: "
                        "$SLEIGH_FMU, else the FMU packaged with the harness)")
    p.add_argument("--json", action="store_true",
                   help="one JSON line of metrics per scenario on stdout")
    p.add_argument("--animate", action="store_true",
                   help="also write NAME.gif: the sleigh (body, knife edge, rotor phase) moving "
                        "along its path (matplotlib + Pillow, at most "
                        f"{defaults.ANIMATION_FRAMES} frames)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the outputs of earlier runs of the same names in DIR (without "
                        "it, an existing NAME.csv, NAME.png, NAME.json or NAME.gif is refused)")
    p.add_argument("--jobs", type=positive_int, default=None, metavar="N",
                   help="processes running the files side by side (default: one per core, at "
                        "most one per file); with more than one, every run ends before any "
                        "file is written, so a failure writes nothing")
    p.add_argument("--engine", choices=defaults.TURN_ENGINES, default=None,
                   help="native: the plant and the controller FMU's C core on the native master "
                        "(one C call a run); python: the harness's loop (needed for [path], "
                        "[plan] and module:Class laws); default: native where every law is "
                        "built in and the plant is FMI 2.0, else python")
    p.add_argument("--ssp", default=None, metavar="OUT.ssp",
                   help="write the one scenario FILE as an SSP 1.0 archive (plant and controller "
                        "FMUs, every law parameter, the connections with units, the duration) "
                        "and run nothing; laws the controller FMU does not build in are refused")
    p.set_defaults(handler=_run)
