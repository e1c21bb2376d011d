"""docs/robustness.md is what the tests check: its tables are regenerated
from the ROBUSTNESS lines of the passing bad-input tests and must be equal."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from helpers.paths import ROOT


@pytest.mark.skipif(bool(os.environ.get("SLEIGH_SANITIZED")),
                    reason="the same tests run in this session already")
def test_robustness_tables_are_up_to_date():
    run = subprocess.run([sys.executable, str(ROOT / "docs" / "make_robustness.py"), "--check"],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert run.returncode == 0, run.stdout[-5000:] + run.stderr[-2000:]


def test_every_test_the_harness_table_names_exists():
    """The hand-written table of docs/robustness.md (the harness's hostile inputs) names its
    tests as `FILE::FUNCTION` or `FILE`; each must be a test file with that function."""
    import ast
    import re

    text = (ROOT / "docs" / "robustness.md").read_text()
    section = text.split("## The harness: hostile files", 1)[1].split("<!-- BEGIN GENERATED", 1)[0]
    named = re.findall(r"`(test_\w+\.py)(?:::(test_\w+))?`", section)
    assert len(named) > 40, named
    for file, function in named:
        path = ROOT / "tests" / file
        assert path.is_file(), file
        if function:
            tree = ast.parse(path.read_text())
            defined = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
            assert function in defined, f"{file}::{function}"
