"""``index.html`` of ``sleigh reproduce``: the numbers beside the paper's (each under its
label and unit from :mod:`harness.paper.quantities`), the turn's animation, every figure
with all its CSVs, and a list linking every file of the folder."""
from __future__ import annotations

import html
import re
from pathlib import Path
from typing import Any
from urllib.parse import quote

from ..fileio import atomic_write_text, is_temporary
from .quantities import quantity

__all__ = ["write_index", "PAPER_DOI"]

#: The paper, for the page's readers (Nonlinear Dynamics, 2018).
PAPER_DOI = "10.1007/s11071-018-4230-1"


def _figure_csvs(out: Path, png: str, csv: str) -> list[str]:
    """The figure's CSV and its siblings (``figure_2.csv`` and ``figure_2b.csv``)."""
    stem = re.escape(Path(png).stem)
    siblings = sorted(p.name for p in out.iterdir()
                      if re.fullmatch(f"{stem}[a-z]?\\.csv", p.name) and p.name != csv)
    return [csv] + siblings


def _link(name: str, text: str | None = None) -> str:
    return f'<a href="{html.escape(quote(name))}">{html.escape(text or name)}</a>'


def write_index(report: Any) -> Path:
    """index.html of a :class:`harness.paper.report.Report` (not imported here: the report
    imports this module): the comparison table (every key with its label and unit from
    :mod:`harness.paper.quantities`), the other numbers, the turn's animation, every figure
    with all its CSVs, and a list linking every file of the folder."""
    out = report.out_dir
    rows = []
    for c in report.comparisons:
        rows.append("<tr><td>{} <code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                    "</tr>".format(html.escape(c.label), html.escape(c.name),
                                   html.escape(_fmt(c.ours)), html.escape(_fmt(c.paper)),
                                   html.escape(c.unit), html.escape(c.note)))
    others = []
    for key, value in report.extra.items():
        known = quantity(key)
        others.append("<tr><td>{} <code>{}</code></td><td>{}</td><td>{}</td></tr>".format(
            html.escape(known.label), html.escape(key), html.escape(_fmt(value)),
            html.escape(known.unit)))
    figures = []
    for gif, caption in report.animations:
        figures.append(f'<figure id="{html.escape(Path(gif).stem)}"><img src="{html.escape(quote(gif))}" '
                       f'alt="{html.escape(caption)}"><figcaption>{html.escape(caption)} '
                       f"({_link(gif, 'GIF')})</figcaption></figure>")
    for png, csv, caption in report.figures:
        data = ", ".join(_link(name) for name in _figure_csvs(out, png, csv))
        figures.append(f'<figure id="{html.escape(Path(png).stem)}"><img src="{html.escape(quote(png))}" '
                       f'alt="{html.escape(caption)}"><figcaption>{html.escape(caption)} '
                       f"(data: {data})</figcaption></figure>")
    files = "".join(f"<li>{_link(p.name)} ({p.stat().st_size:,} bytes)</li>"
                    for p in sorted(out.iterdir())
                    if p.is_file() and p.name != "index.html" and not is_temporary(p.name))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Chaplygin sleigh: reproduction</title>
<link rel="icon" href="data:,">
<style>body{{font-family:sans-serif;max-width:1100px;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:3px 8px;font-size:90%}}img{{max-width:100%}}
code{{color:#666;font-size:85%}}figure{{margin:1.5em 0}}</style></head><body>
<h1>Sinusoidal control of the dissipative Chaplygin sleigh: reproduction</h1>
<p>Every number below was computed by this run through <code>ChaplyginSleigh.fmu</code> and the
harness, beside the value the paper publishes (V. Fedonyuk &amp; P. Tallapragada, Nonlinear
Dynamics, 2018, <a href="https://doi.org/{PAPER_DOI}">doi:{PAPER_DOI}</a>; equation numbers are
the paper's). SI units. Also in {_link("summary.json")}.</p>
<table><tr><th>quantity</th><th>ours</th><th>paper</th><th>unit</th><th>note</th></tr>
{''.join(rows)}</table>
{f'<h2>Other numbers</h2><table><tr><th>quantity</th><th>value</th><th>unit</th></tr>{"".join(others)}</table>' if others else ''}
{''.join(figures)}
<h2>Files</h2><ul>{files}</ul>
</body></html>
"""
    return atomic_write_text(out / "index.html", page)


def _fmt(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_fmt(v) for v in value) or "none"
    return str(value)
