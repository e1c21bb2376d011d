"""docs/tutorial.ipynb: stored clean (no outputs, no machine paths), its eight steps in order,
and executed by nbmake's runner (what ``pytest --nbmake docs/tutorial.ipynb`` runs) from the
repository, with the numbers it prints checked."""
from __future__ import annotations

import json
import math
import os
import re

import pytest

from helpers.paths import ROOT

pytestmark = pytest.mark.skipif(os.environ.get("SLEIGH_SANITIZED") == "1",
                                reason="documentation, not memory: not under ./build.sh sanitize")

NOTEBOOK = ROOT / "docs" / "tutorial.ipynb"
STEPS = ("Load the FMU in fmpy", "open-loop limit cycle", "Harmonic balance", "feedforward",
         "The turn", "controller of your own", "scenario file", "SSP system in libcosim")


def test_the_stored_notebook_is_clean_and_in_order():
    text = NOTEBOOK.read_text()
    notebook = json.loads(text)
    code = [c for c in notebook["cells"] if c["cell_type"] == "code"]
    assert code and all(c["outputs"] == [] and c["execution_count"] is None for c in code)
    for machine_path in (str(ROOT), "/work/", "/home/", "/tmp/", "/root/"):
        assert machine_path not in text
    headings = [line for c in notebook["cells"] if c["cell_type"] == "markdown"
                for line in "".join(c["source"]).splitlines() if line.startswith("## ")]
    positions = [next(i for i, h in enumerate(headings) if step in h) for step in STEPS]
    assert positions == sorted(positions), headings


def test_the_tutorial_runs_and_prints_the_papers_numbers():
    from nbmake.nb_run import NotebookRun

    result = NotebookRun(NOTEBOOK, default_timeout=300).execute()
    assert result.error is None, result.error.trace
    printed = "\n".join(output.get("text", "") for cell in result.nb.cells
                        if cell["cell_type"] == "code" for output in cell["outputs"]
                        if output["output_type"] == "stream" and output["name"] == "stdout")
    assert "converged: True" in printed
    assert "A = -1.140325 N m" in printed  # the paper's Section 5
    libcosim = re.search(r"libcosim: theta_bar at 300 s = ([-\d.]+) rad \(harness: ([-\d.]+) rad\)",
                         printed)
    assert libcosim, printed
    heading, harness_heading = float(libcosim.group(1)), float(libcosim.group(2))
    assert abs(heading - math.pi / 2) < 0.01 and abs(heading - harness_heading) < 1e-3
    assert "['index.html', 'quarter-turn.csv', 'quarter-turn.json', 'quarter-turn.png']" in printed
