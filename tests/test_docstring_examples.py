"""The examples in the harness's docstrings (the ``>>>`` lines the API reference shows, built by
``./build.sh docs``) run as doctests: every module of the package that has one is found here,
so an example added anywhere is run, and a wrong one fails."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from helpers.paths import ROOT

pytestmark = pytest.mark.skipif(os.environ.get("SLEIGH_SANITIZED") == "1",
                                reason="documentation, not memory: not under ./build.sh sanitize")

MODULES = sorted(path.relative_to(ROOT).as_posix()
                 for path in (ROOT / "harness").rglob("*.py") if ">>> " in path.read_text())


def test_the_docstrings_have_examples():
    """The harmonic balance, the feedforward amplitude, the communication grid and the
    feedforward's derivatives carry runnable examples (more may be added)."""
    for module in ("harness/analysis/harmonic_balance.py", "harness/analysis/feedforward.py",
                   "harness/simulation/grid.py", "harness/control/feedforward.py"):
        assert module in MODULES, module


def test_the_docstring_examples_run_as_doctests():
    """pytest --doctest-modules over exactly the modules with examples, in a fresh process
    (as a reader would paste them: the package imported, nothing else)."""
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "--doctest-modules", "--rootdir", str(ROOT), "-o", "addopts=",
                           *MODULES], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    import re

    passed = re.search(r"(\d+) passed", done.stdout.splitlines()[-1])
    assert passed and int(passed.group(1)) >= len(MODULES), done.stdout[-2000:]
