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
