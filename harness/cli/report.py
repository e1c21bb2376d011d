"""Command ``reproduce``: every figure and number of the paper into one folder."""
from __future__ import annotations

import argparse
from typing import Any

from .. import defaults
from .main import add_fmu_option, add_json_option


def _reproduce(args: argparse.Namespace) -> dict[str, Any]:
    from ..paper.report import reproduce

    report = reproduce(args.out, fmu_path=args.fmu, include_sweeps=not args.no_sweeps,
                       quiet=args.quiet)
    return {"out": str(report.out_dir), "figures": [f[0] for f in report.figures],
            "summary": str(report.out_dir / "summary.json"),
            "index": str(report.out_dir / "index.html"),
            "wall_time_s": report.extra.get("wall_time_s")}


def _text(result: dict[str, Any]) -> str:
    return (f"wrote {len(result['figures'])} figures, {result['summary']} and {result['index']} "
            f"in {result['wall_time_s']:.1f} s")


def add_commands(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="reproduce the paper's Figures 2-12 and numbers")
    p.add_argument("--out", default=defaults.REPRODUCE_OUT, help="output folder")
    add_fmu_option(p)
    p.add_argument("--no-sweeps", action="store_true", help="skip Figures 9-12")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_json_option(p)
    p.set_defaults(handler=_reproduce, text=_text)
