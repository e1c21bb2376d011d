"""The FMU archive's sources/ (harness/fmu/packaging.py): the C by role (fmu/src/common,
plant, controller) meets there flat, so two sources of one name are refused, not one lost."""
from __future__ import annotations

import subprocess
import sys
import zipfile

from helpers.paths import C_COMMON, C_PLANT, ROOT

PLANT_SOURCES = [C_PLANT / name for name in ("sleigh_model.c", "sleigh_math.c", "dopri54.c",
                                             "sleigh_instance.c", "sleigh_plant.c", "fmi2_glue.c")]


def _pack(tmp_path, sources):
    binary = tmp_path / "ChaplyginSleigh.so"
    binary.write_bytes(b"\x7fELF not a library: packaging does not load it")
    out = tmp_path / "packed.fmu"
    done = subprocess.run([sys.executable, "-m", "harness.fmu.packaging",
                           "--model-description", str(ROOT / "fmu" / "modelDescription.xml"),
                           "--binary", str(binary),
                           "--documentation", str(ROOT / "fmu" / "documentation" / "index.html"),
                           "--sources", *map(str, sources), "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True)
    return done, out


def test_sources_from_every_folder_are_flat_in_the_archive(tmp_path):
    sources = PLANT_SOURCES + [C_COMMON / "sleigh_host.c", C_COMMON / "sleigh_host.h"]
    done, out = _pack(tmp_path, sources)
    assert done.returncode == 0, done.stderr
    with zipfile.ZipFile(out) as archive:
        names = {n for n in archive.namelist() if n.startswith("sources/")}
        assert names == {f"sources/{s.name}" for s in sources}
        assert archive.read("sources/sleigh_host.c") == (C_COMMON / "sleigh_host.c").read_bytes()


def test_two_sources_of_one_name_are_refused(tmp_path):
    other = tmp_path / "other"
    other.mkdir()
    (other / "sleigh_model.c").write_text("/* another file of the same name */\n")
    sources = PLANT_SOURCES + [C_COMMON / "sleigh_host.c", other / "sleigh_model.c"]
    done, out = _pack(tmp_path, sources)
    assert done.returncode != 0
    assert done.stderr.strip().splitlines()[-1] == \
        "packaging: two sources named sleigh_model.c: sources/ is flat"
    assert not out.exists()
