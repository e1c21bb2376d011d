"""A second validator: `fmutool -check` (fmu-manipulation-toolbox) passes
both FMUs, and fails a deliberately broken copy (so the check is not
vacuous)."""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from helpers.paths import FMU3_PATH

FMUTOOL = Path(sys.executable).with_name("fmutool")
pytestmark = pytest.mark.skipif(not FMUTOOL.exists(), reason="fmu-manipulation-toolbox missing")


def _check(path: Path) -> tuple[int, str]:
    run = subprocess.run([str(FMUTOOL), "-input", str(path), "-check"], capture_output=True,
                         text=True, timeout=120)
    return run.returncode, run.stdout + run.stderr


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_fmutool_check_passes(fmu_path, version):
    path = fmu_path if version == "2.0" else FMU3_PATH
    code, out = _check(path)
    print(out)
    assert code == 0, out
    assert f"This FMU seems to be compliant with FMI-{version}." in out
    assert f"No semantic error against the FMI-{version[0]} standard." in out
    assert "ERROR" not in out


def test_fmutool_check_fails_a_broken_fmu(fmu_path, tmp_path):
    broken = tmp_path / "broken.fmu"
    shutil.copy(fmu_path, broken)
    with zipfile.ZipFile(fmu_path) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'causality="input" variability="continuous"',
                                    b'causality="input" variability="fixed"')
            dst.writestr(item, data)
    code, out = _check(broken)
    assert code != 0
    assert "causality='input' and variability='fixed' cannot be combined" in out
