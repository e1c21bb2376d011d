"""Reports of a regression run (:class:`harness.regression.references.RegressionReport`): an HTML page
of every failing signal against its funnel, and JUnit XML for CI systems.

``write_html_report(report, folder)`` writes ``folder/index.html`` (a table of the scenarios,
then for each failing signal its message and ``folder/SCENARIO--SIGNAL.png``: the reference
and the actual curve, and below them ``actual - reference`` inside the funnel ``+/- (abs +
rel |reference|)``).  ``write_junit(report, path)`` writes one ``<testsuite>`` with a
``<testcase classname=SCENARIO name=SIGNAL>`` per compared signal (a ``<failure>`` with the
deviation's message when it leaves its funnel) and one ``structure`` test case per scenario
whose time grid or signal set differs.  Every file goes through :mod:`harness.fileio`
(temporary name + rename, all files of the page together); an existing page or XML file is
not replaced without ``overwrite=True`` (``sleigh regression --overwrite``).
"""
from __future__ import annotations

import html
import io
import math
import re
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from urllib.parse import quote

from ..errors import OutputError, reports_os_errors
from ..fileio import atomic_paths, atomic_write_text
from .references import RegressionReport, ScenarioComparison, SignalFunnel

__all__ = ["REPORT_INDEX", "write_html_report", "write_junit", "junit_xml", "plot_name",
           "refuse_existing"]

REPORT_INDEX = "index.html"
JUNIT_SUITE = "sleigh regression"


def plot_name(scenario: str, signal: str) -> str:
    """The PNG file name of a failing signal (characters other than letters, digits, ``._-``
    replaced by ``_``: scenario names come from users' files)."""
    def safe(text: str) -> str:
        return re.sub(r"[^A-Za-z0-9_.-]", "_", text)[:80] or "_"
    return f"{safe(scenario)}--{safe(signal)}.png"


def refuse_existing(path: Path, overwrite: bool, option: str) -> None:
    """OutputError if ``path`` exists and ``overwrite`` is false (names the option)."""
    if not overwrite and (path.exists() or path.is_symlink()):
        raise OutputError(f"{option} {path} exists; pass --overwrite to replace it")


def _plot(stream: io.BytesIO, scenario: str, name: str, signal: SignalFunnel) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    t = signal.time
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    top.plot(t, signal.reference, lw=1.6, label="reference")
    top.plot(t, signal.actual, "--", lw=1.2, label="actual")
    top.set(ylabel=name, title=f"{scenario}: {name}")
    top.legend(fontsize=8)
    width = signal.upper - signal.reference
    bottom.fill_between(t, -width, width, color="tab:green", alpha=0.3,
                        label="funnel (abs + rel |reference|)")
    difference = signal.actual - signal.reference
    bottom.plot(t, difference, lw=1.2, color="tab:orange", label="actual - reference")
    outside = signal.error > 0.0
    bottom.plot(t[outside], np.where(np.isfinite(difference[outside]), difference[outside],
                                     0.0), "x", color="tab:red", label="outside the funnel")
    bottom.set(xlabel="t (s)", ylabel=f"{name} - reference")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(stream, format="png", dpi=90)
    plt.close(fig)


def _failing(comparison: ScenarioComparison) -> list[tuple[str, SignalFunnel, str]]:
    messages = {d.signal: d.message() for d in comparison.deviations}
    return [(name, comparison.funnels[name], messages[name])
            for name in comparison.funnels if name in messages]


def _page(report: RegressionReport, images: dict[tuple[str, str], str]) -> str:
    rows, sections = [], []
    for comparison in report.comparisons:
        status = "passed" if comparison.passed else "FAILED"
        worst = max(comparison.worst_ratio.values(), default=0.0)
        worst_text = "inf" if math.isinf(worst) else f"{worst:.3g}"
        rows.append(f"<tr><td>{html.escape(comparison.scenario)}</td><td>{status}</td>"
                    f"<td>{len(comparison.funnels)}</td><td>{len(comparison.deviations)}</td>"
                    f"<td>{worst_text}</td></tr>")
        for problem in comparison.problems:
            sections.append(f"<p class=\"problem\">{html.escape(problem)}</p>")
        for name, _, message in _failing(comparison):
            image = images[(comparison.scenario, name)]
            sections.append(
                f"<section><h2>{html.escape(comparison.scenario)}: {html.escape(name)}</h2>"
                f"<p>{html.escape(message)}</p><img src=\"{quote(image)}\" "
                f"alt=\"{html.escape(comparison.scenario)} {html.escape(name)}: reference, "
                f"actual and funnel\" width=\"720\"></section>")
    verdict = ("Every signal stays inside its funnel." if report.passed else
               f"{sum(len(c.deviations) for c in report.comparisons)} signal(s) leave their "
               "funnel.")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<title>sleigh regression</title><style>body{font-family:sans-serif;margin:2em}"
            "table{border-collapse:collapse}td,th{border:1px solid #aaa;padding:2px 8px}"
            ".problem{color:#a00}</style></head><body>\n<h1>sleigh regression</h1>\n"
            f"<p>{verdict} A sample fails where |actual - reference| &gt; abs + rel "
            "|reference| (the funnel; see harness.regression.references).</p>\n"
            "<table><tr><th>scenario</th><th>result</th><th>signals</th><th>failing</th>"
            "<th>worst |difference| / band</th></tr>\n" + "\n".join(rows) + "</table>\n"
            + "\n".join(sections) + "\n</body></html>\n")


@reports_os_errors
def write_html_report(report: RegressionReport, folder: Path, overwrite: bool = False) -> Path:
    """Write ``folder/index.html`` and a PNG per failing signal; the page's path."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"--report {folder} exists and is not a folder")
    index = folder / REPORT_INDEX
    refuse_existing(index, overwrite, "--report")
    images: dict[tuple[str, str], str] = {}
    payloads: list[tuple[Path, bytes]] = []
    for comparison in report.comparisons:
        for name, signal, _ in _failing(comparison):
            file_name = plot_name(comparison.scenario, name)
            if file_name in images.values():  # two names made alike by plot_name
                file_name = f"{len(images)}-{file_name}"
            images[(comparison.scenario, name)] = file_name
            stream = io.BytesIO()
            _plot(stream, comparison.scenario, name, signal)
            payloads.append((folder / file_name, stream.getvalue()))
    for path, _ in payloads:
        refuse_existing(path, overwrite, "--report")
    payloads.append((index, _page(report, images).encode("utf-8")))
    folder.mkdir(parents=True, exist_ok=True)
    with atomic_paths([path for path, _ in payloads]) as temporaries:
        for temporary, (_, data) in zip(temporaries, payloads):
            temporary.write_bytes(data)
    return index


def junit_xml(report: RegressionReport) -> str:
    """The report as JUnit XML: one testsuite, a testcase per scenario and signal."""
    suite = ElementTree.Element("testsuite", name=JUNIT_SUITE)
    tests = failures = 0
    for comparison in report.comparisons:
        messages = {d.signal: d.message() for d in comparison.deviations}
        if comparison.problems:
            case = ElementTree.SubElement(suite, "testcase", classname=comparison.scenario,
                                          name="structure")
            failure = ElementTree.SubElement(case, "failure", message=comparison.problems[0],
                                             type="structure")
            failure.text = "\n".join(comparison.problems)
            tests, failures = tests + 1, failures + 1
        for name in comparison.funnels:
            case = ElementTree.SubElement(suite, "testcase", classname=comparison.scenario,
                                          name=name)
            tests += 1
            if name in messages:
                failure = ElementTree.SubElement(case, "failure", message=messages[name],
                                                 type="funnel")
                failure.text = messages[name]
                failures += 1
    suite.set("tests", str(tests))
    suite.set("failures", str(failures))
    suite.set("errors", "0")
    suite.set("skipped", "0")
    root = ElementTree.Element("testsuites", name=JUNIT_SUITE, tests=str(tests),
                               failures=str(failures), errors="0")
    root.append(suite)
    ElementTree.indent(root)
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            + ElementTree.tostring(root, encoding="unicode") + "\n")


@reports_os_errors
def write_junit(report: RegressionReport, path: Path, overwrite: bool = False) -> Path:
    """Write :func:`junit_xml` to ``path`` (atomically); the path."""
    path = Path(path)
    refuse_existing(path, overwrite, "--junit")
    if path.parent != Path(""):
        path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(path, junit_xml(report))
