"""The Linux binaries load on glibc 2.17 (manylinux2014: RHEL/CentOS 7 and later): no
versioned symbol newer than GLIBC_2.17 in any .so of any FMU (dist/*.fmu, the FMUs inside
the SSP archive and the harness's package data, every platform they hold: x86_64 and
aarch64) nor in the native master.  Before fmu/src/common/sleigh_glibc.h the plant asked for
pow@GLIBC_2.29."""
from __future__ import annotations

import io
import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from helpers.paths import C_COMMON, ROOT, SSP_PATH

OLDEST = (2, 17)
MASTER = ROOT / "harness" / "data" / "sleigh_master.so"
SHOOTING = ROOT / "harness" / "data" / "sleigh_shooting.so"

pytestmark = pytest.mark.skipif(shutil.which("objdump") is None, reason="no objdump (binutils)")


def _shared_objects() -> list[tuple[str, bytes]]:
    """(label, bytes) of every .so in every FMU the project ships, and of the master."""
    fmus = [(str(p.relative_to(ROOT)), p.read_bytes())
            for folder in ("dist", "harness/data") for p in sorted((ROOT / folder).glob("*.fmu"))]
    if SSP_PATH.is_file():
        with zipfile.ZipFile(SSP_PATH) as ssp:
            fmus += [(f"{SSP_PATH.name}!{n}", ssp.read(n)) for n in ssp.namelist() if n.endswith(".fmu")]
    found = []
    for label, data in fmus:
        with zipfile.ZipFile(io.BytesIO(data)) as fmu:
            found += [(f"{label}!{n}", fmu.read(n)) for n in sorted(fmu.namelist()) if n.endswith(".so")]
    for library in (MASTER, SHOOTING):  # the native master and the shooting kernel
        if library.is_file():
            found.append((str(library.relative_to(ROOT)), library.read_bytes()))
    return found


def too_new(library: Path) -> list[str]:
    """The dynamic symbols of ``library`` that need a glibc newer than 2.17 ("pow@GLIBC_2.29")."""
    table = subprocess.run(["objdump", "-T", str(library)], check=True, capture_output=True,
                           text=True).stdout
    found = []
    for line in table.splitlines():
        match = re.search(r"\bGLIBC_(\d+)\.(\d+)(?:\.\d+)?\)?\s+(\S+)\s*$", line)
        if match and (int(match.group(1)), int(match.group(2))) > OLDEST:
            found.append(f"{match.group(3)}@GLIBC_{match.group(1)}.{match.group(2)}")
    return found


SHARED_OBJECTS = _shared_objects()


def test_every_linux_binary_is_under_test():
    labels = [label for label, _ in SHARED_OBJECTS]
    assert any("x86_64-linux" in label for label in labels) and any("linux64" in label for label in labels)
    assert MASTER.is_file() and str(MASTER.relative_to(ROOT)) in labels


@pytest.mark.parametrize("label, data", SHARED_OBJECTS, ids=[s[0] for s in SHARED_OBJECTS])
def test_no_symbol_needs_a_glibc_newer_than_2_17(label, data, tmp_path):
    library = tmp_path / "library.so"
    library.write_bytes(data)
    assert too_new(library) == [], label


def test_the_check_sees_pow_at_glibc_2_29(tmp_path):
    """The same call compiled without the header's .symver binds to glibc's newest pow."""
    source = tmp_path / "power.c"
    source.write_text("#include <math.h>\ndouble power(double x, double y) { return pow(x, y); }\n")
    library = tmp_path / "power.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(library), str(source), "-lm"], check=True)
    newest = subprocess.run(["objdump", "-T", str(library)], check=True, capture_output=True,
                            text=True).stdout
    if "GLIBC_2.29" not in newest:
        pytest.skip("this glibc's pow is older than 2.29")
    assert too_new(library) == ["pow@GLIBC_2.29"]
    source.write_text('#include <math.h>\n#include "sleigh_glibc.h"\n'
                      "double power(double x, double y) { return pow(x, y); }\n")
    subprocess.run(["cc", "-shared", "-fPIC", f"-I{C_COMMON}", "-o", str(library),
                    str(source), "-lm"], check=True)
    assert too_new(library) == []
