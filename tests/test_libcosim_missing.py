"""``sleigh system`` where libcosimpy cannot be imported (a real import failure: a
``libcosimpy`` package first on PYTHONPATH whose import raises ImportError, as a missing
shared library would): ``--master all`` skips libcosim with a one-line note and exits 0 with
the other masters' rows; ``--master libcosim`` is one error line, exit 2."""
from __future__ import annotations

import json
import os

import pytest

from helpers.paths import ROOT, SSP_PATH
from helpers.processes import environment, sleigh

REASON = "libcosimc.so: cannot open shared object file (a test's stand-in)"


@pytest.fixture()
def no_libcosim(tmp_path):
    package = tmp_path / "shim" / "libcosimpy"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text(f"raise ImportError({REASON!r})\n")
    return environment(tmp_path, PYTHONPATH=os.pathsep.join([str(package.parent), str(ROOT)]))


def test_master_all_skips_libcosim_with_a_note(tmp_path, no_libcosim):
    if not SSP_PATH.is_file():
        pytest.fail(f"{SSP_PATH} is missing: run ./build.sh first")
    done = sleigh("system", "--ssp", str(SSP_PATH), "--master", "all", "--repeats", "1",
                  "--json", cwd=tmp_path, env=no_libcosim, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines() == [
        f"sleigh system: note: libcosim skipped: libcosimpy cannot be imported (ImportError: "
        f"{REASON})"]
    result = json.loads(done.stdout)
    assert [r["master"] for r in result["runs"]] == ["harness", "harness", "harness", "fmpy"]
    assert result["skipped"] == {"libcosim": f"libcosimpy cannot be imported (ImportError: "
                                             f"{REASON})"}
    assert "harness_jacobi_vs_libcosim" not in result["agreements"]
    assert result["agreements"]["fmpy_vs_harness_jacobi"] < 1e-9


def test_master_libcosim_is_one_error_line(tmp_path, no_libcosim):
    done = sleigh("system", "--ssp", str(SSP_PATH), "--master", "libcosim", cwd=tmp_path,
                  env=no_libcosim, timeout=120)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.splitlines() == [
        f"sleigh system: error: libcosimpy cannot be imported (ImportError: {REASON})"]
