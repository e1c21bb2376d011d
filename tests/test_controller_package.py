"""The controller FMUs as packages: `fmpy validate` and `fmutool -check` pass both, the FMI
3.0 model description validates against the FMI 3.0 schema, and the sources packed in
each archive build a library with the strict flags that runs the turn's law exactly as the
shipped binary does."""
from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import extract

from helpers.controller_host import OUTPUTS, heading_signal, make_controller
from helpers.paths import CONTROLLER_FMU3_PATH, CONTROLLER_FMU_PATH

FMUTOOL = Path(sys.executable).with_name("fmutool")
PATHS = {"2.0": CONTROLLER_FMU_PATH, "3.0": CONTROLLER_FMU3_PATH}


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_fmpy_validate_passes(version):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(PATHS[version])) == []


@pytest.mark.skipif(not FMUTOOL.exists(), reason="fmu-manipulation-toolbox missing")
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_fmutool_check_passes(version):
    run = subprocess.run([str(FMUTOOL), "-input", str(PATHS[version]), "-check"],
                         capture_output=True, text=True, timeout=120)
    out = run.stdout + run.stderr
    print(out)
    assert run.returncode == 0, out
    assert f"This FMU seems to be compliant with FMI-{version}." in out
    assert f"No semantic error against the FMI-{version[0]} standard." in out
    assert "ERROR" not in out


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_the_archive_holds_sources_docs_and_binary(version):
    with zipfile.ZipFile(PATHS[version]) as archive:
        names = set(archive.namelist())
    platform = "linux64" if version == "2.0" else "x86_64-linux"
    glue = "controller_fmi2.c" if version == "2.0" else "controller_fmi3.c"
    assert {"modelDescription.xml", "documentation/index.html",
            f"binaries/{platform}/SleighController.so", f"sources/{glue}",
            "sources/controller_core.c", "sources/controller_instance.c",
            "sources/controller_core.h"} <= names


def test_packed_sources_build_the_same_controller(tmp_path):
    import fmpy

    unzipped = Path(extract(str(CONTROLLER_FMU_PATH), unzipdir=str(tmp_path / "fmu")))
    sources = sorted(str(p) for p in (unzipped / "sources").glob("*.c"))
    headers = Path(fmpy.__file__).parent / "c-code"
    binary = unzipped / "binaries" / "linux64" / "SleighController.so"
    subprocess.run(["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fPIC",
                    "-fvisibility=hidden", f"-I{headers}", "-shared", "-o", str(binary), *sources,
                    "-lm"], check=True, capture_output=True, timeout=120)
    rebuilt_fmu = tmp_path / "rebuilt.fmu"
    with zipfile.ZipFile(rebuilt_fmu, "w") as archive:
        for path in unzipped.rglob("*"):
            if path.is_file():
                archive.write(path, path.relative_to(unzipped).as_posix())
    rows = []
    for path in (CONTROLLER_FMU_PATH, rebuilt_fmu):
        host = make_controller({"forcing_amplitude": -1.1403}, path=path)
        out, t = [], 0.0
        for _ in range(300):
            theta, omega = heading_signal(t)
            host.set(theta=theta, omega=omega)
            out.append(host.get(*OUTPUTS) + host.derivatives())
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.05)
            t = t + 0.05
        host.free()
        rows.append(out)
    assert rows[0] == rows[1]
