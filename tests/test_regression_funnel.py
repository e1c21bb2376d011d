"""The regression's tolerance funnel (harness.regression.funnel): a hand-computed case, the
bounds and errors of LBL's pyfunnel itself where the definitions coincide, and
``sleigh regression --report DIR --junit FILE`` on a perturbed and an unperturbed reference."""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree
from html.parser import HTMLParser
from urllib.parse import unquote

import numpy as np
import pyfunnel
import pytest

from harness.regression import (DEFAULT_DIRECTORY, Band, SignalTable, compare_tables, funnel,
                                funnel_errors, read_table, write_table)
from helpers.paths import ROOT

SLEIGH = ROOT / ".venv" / "bin" / "sleigh"


def test_the_funnel_of_a_hand_computed_case():
    """reference (0, 1, -2, 4), abs 0.1, rel 0.5: half-widths 0.1, 0.6, 1.1, 2.1."""
    reference = np.array([0.0, 1.0, -2.0, 4.0])
    lower, upper = funnel(reference, Band(0.1, 0.5))
    np.testing.assert_allclose(lower, [-0.1, 0.4, -3.1, 1.9], rtol=0, atol=1e-15)
    np.testing.assert_allclose(upper, [0.1, 1.6, -0.9, 6.1], rtol=0, atol=1e-15)
    errors = funnel_errors(np.array([0.05, 1.7, -3.2, math.nan]), lower, upper)
    np.testing.assert_allclose(errors[:3], [0.0, 0.1, 0.1], rtol=0, atol=1e-15)
    assert errors[3] == math.inf
    table = SignalTable(time=np.arange(4.0), signals={"s": reference})
    actual = SignalTable(time=np.arange(4.0), signals={"s": np.array([0.05, 1.7, -3.2, 4.0])})
    (deviation,) = compare_tables("hand", table, actual, {"*": Band(0.1, 0.5)}).deviations
    assert (deviation.time, deviation.worst_time) == (1.0, 1.0)  # 0.7/0.6 > 1.2/1.1


@pytest.mark.skipif(os.environ.get("SLEIGH_SANITIZED") == "1",
                    reason="pyfunnel's own binary is not the code under ./build.sh sanitize")
@pytest.mark.parametrize("band", [Band(1e-3, 0.0), Band(0.0, 1e-2)])
def test_the_funnel_is_pyfunnels_where_the_definitions_coincide(tmp_path, band):
    """With abs or rel zero, pyfunnel's tolerance max(atoly, ltoly |y|) is the band abs + rel
    |y|: its lowerBound/upperBound (vertices offset by 1e-10 s in time) and errors.csv agree
    with ours on the packaged open-loop reference of u, perturbed at two samples."""
    table = read_table(DEFAULT_DIRECTORY / "open_loop_A2.csv")
    time, reference = table.time, table.signals["u"]
    actual = reference.copy()
    actual[30] += 2e-2
    actual[60] -= 3e-2
    out = tmp_path / "pyfunnel"
    status = pyfunnel.compareAndReport(time, reference, time, actual, outputDirectory=str(out),
                                       atoly=band.abs, ltoly=band.rel)
    assert status == 0

    def curve(name):
        data = np.loadtxt(out / f"{name}.csv", delimiter=",", skiprows=1)
        return np.interp(time, data[:, 0], data[:, 1])

    lower, upper = funnel(reference, band)
    slope = np.max(np.abs(np.diff(reference) / np.diff(time)))
    np.testing.assert_allclose(curve("lowerBound"), lower, rtol=0, atol=2e-10 * max(1, slope))
    np.testing.assert_allclose(curve("upperBound"), upper, rtol=0, atol=2e-10 * max(1, slope))
    errors = funnel_errors(actual, lower, upper)
    assert np.count_nonzero(errors) == 2
    np.testing.assert_allclose(curve("errors"), errors, rtol=0, atol=1e-15)


class _Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sources = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.sources.append(dict(attrs)["src"])


def _sleigh(*args):
    return subprocess.run([str(SLEIGH), *args], capture_output=True, text=True, timeout=120,
                          cwd=ROOT)


def _junit(path):
    root = ElementTree.parse(path).getroot()
    assert root.tag == "testsuites"
    (suite,) = root.findall("testsuite")
    return suite


def test_a_perturbed_result_fails_with_a_report_and_junit(tmp_path):
    references = tmp_path / "references"
    references.mkdir()
    shutil.copy(DEFAULT_DIRECTORY / "tolerances.json", references)
    table = read_table(DEFAULT_DIRECTORY / "open_loop_A2.csv")
    signals = {name: values.copy() for name, values in table.signals.items()}
    signals["omega"][50:] += 3e-4
    write_table(references / "open_loop_A2.csv", SignalTable(table.time, signals))
    report, junit = tmp_path / "report", tmp_path / "ci" / "regression.xml"
    done = _sleigh("regression", "--scenario", "open_loop_A2", "--dir", str(references),
                   "--report", str(report), "--junit", str(junit))
    assert done.returncode == 1, done.stderr
    page = (report / "index.html").read_text()
    assert "open_loop_A2: omega" in page and "omega left its band at t = 25 s" in page
    parser = _Images()
    parser.feed(page)
    assert [unquote(s) for s in parser.sources] == ["open_loop_A2--omega.png"]
    assert (report / "open_loop_A2--omega.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    suite = _junit(junit)
    cases = suite.findall("testcase")
    assert (suite.get("tests"), suite.get("failures")) == (str(len(signals)), "1")
    assert len(cases) == len(signals)
    failing = [c for c in cases if c.find("failure") is not None]
    assert [(c.get("classname"), c.get("name")) for c in failing] == [("open_loop_A2", "omega")]
    assert failing[0].find("failure").get("message").startswith(
        "open_loop_A2: omega left its band at t = 25 s")
    assert not list(tmp_path.rglob("*.tmp"))


def test_the_unperturbed_references_pass_and_existing_files_need_overwrite(tmp_path):
    report, junit = tmp_path / "report", tmp_path / "regression.xml"
    args = ("regression", "--scenario", "open_loop_A2", "--scenario", "feedforward_vnet02",
            "--report", str(report), "--junit", str(junit))
    done = _sleigh(*args)
    assert done.returncode == 0, done.stderr
    suite = _junit(junit)
    columns = [len(read_table(DEFAULT_DIRECTORY / f"{n}.csv").signals)
               for n in ("open_loop_A2", "feedforward_vnet02")]
    assert (suite.get("tests"), suite.get("failures")) == (str(sum(columns)), "0")
    assert {c.get("classname") for c in suite.findall("testcase")} == {"open_loop_A2",
                                                                       "feedforward_vnet02"}
    assert "Every signal stays inside its funnel" in (report / "index.html").read_text()
    assert sorted(p.name for p in report.iterdir()) == ["index.html"]
    again = _sleigh(*args)
    assert again.returncode == 2 and "Traceback" not in again.stderr
    assert again.stderr.strip().endswith("exists; pass --overwrite to replace it")
    assert _sleigh(*args, "--overwrite").returncode == 0


def test_report_with_update_is_refused():
    done = _sleigh("regression", "--update", "--junit", "x.xml")
    assert done.returncode == 2
    assert "--report and --junit report a comparison" in done.stderr
