"""The README's libcosim snippet: run as written (a real Python process in the repository
folder, so ``dist/SleighTurn.ssp`` resolves), it prints a few lines, not libcosim's and the
FMI Library's debug output, and theta_mean at 300 s equals the harness master's on the
same exchange (Jacobi: libcosim's step-delayed exchange)."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pytest

from helpers.libcosim_snippet import MARKER, SNIPPET, block_after_marker
from helpers.paths import ROOT, SSP_PATH

pytestmark = pytest.mark.skipif(bool(os.environ.get("SLEIGH_SANITIZED")),
                                reason="libcosim itself is not built for the sanitizers")


def test_the_snippet_is_quiet_and_prints_theta_mean_at_300_s():
    if not SSP_PATH.is_file():
        pytest.fail(f"{SSP_PATH} is missing: run ./build.sh first")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", SNIPPET], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = (done.stdout + done.stderr).splitlines()
    assert len(lines) < 20, lines[:5]
    assert not any("[debug]" in line or "[trace]" in line for line in lines)
    found = re.fullmatch(r"theta_mean at 300 s: (\S+) rad", done.stdout.strip())
    assert found, done.stdout
    snippet_theta = float(found.group(1))
    harness = subprocess.run([sys.executable, "-m", "harness", "system", "--ssp", str(SSP_PATH),
                              "--master", "harness", "--exchange", "jacobi", "--json"],
                             cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert harness.returncode == 0, harness.stderr
    expected = json.loads(harness.stdout)["heading_final"]
    print(f"snippet {snippet_theta!r}, harness (jacobi) {expected!r}")
    assert abs(snippet_theta - expected) < 1e-6
    assert abs(snippet_theta - 1.5740386) < 1e-6   # the README's table (libcosim, Jacobi)


def test_the_documented_snippet_is_the_tested_one():
    """The block after the marker, in README.md or a page of docs/, is SNIPPET."""
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    blocks = [(page, block_after_marker(page.read_text())) for page in pages]
    blocks = [(page, block) for page, block in blocks if block is not None]
    assert blocks, f"no {MARKER} in README.md or docs/*.md"
    for page, block in blocks:
        assert block == SNIPPET, f"{page.name}: the libcosim snippet differs from " \
                                 "tests/helpers/libcosim_snippet.py"
