"""A truncated shared library is refused before it is loaded (real ``sleigh`` processes):
``dlopen`` maps segments past the end of a cut file and the first touch of them is a SIGBUS
(exit status 135, nothing printed).  Each command exits 2 with one line naming the file."""
from __future__ import annotations

import pytest

from harness.errors import PlantError
from harness.fmu.binary import check_library
from helpers import broken_fmus
from helpers.native_runs import sleigh
from helpers.paths import CONTROLLER_FMU_PATH, FMU3_PATH, FMU_PATH, ROOT, SSP_PATH

TURN = ("turn", "--duration", "20", "--turn-time", "10", "--json")


def _one_line(done) -> str:
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and done.stdout == "" and len(lines) == 1, (done.returncode, done.stderr)
    return lines[0]


@pytest.mark.parametrize("fmu, library", [(FMU_PATH, "binaries/linux64/ChaplyginSleigh.so"),
                                          (FMU3_PATH, "binaries/x86_64-linux/ChaplyginSleigh.so")],
                         ids=["fmi2", "fmi3"])
def test_a_plant_fmu_with_a_truncated_library_is_one_line_exit_2(tmp_path, fmu, library):
    cut = broken_fmus.truncated_binaries(fmu, tmp_path / "cut.fmu")
    line = _one_line(sleigh(*TURN, "--engine", "python", "--fmu", str(cut)))
    assert f"the shared library {cut} ({library}) is truncated (" in line, line
    assert "loadable segment" in line or "section header table" in line, line


def test_a_controller_fmu_with_a_truncated_library_is_one_line_exit_2(tmp_path):
    cut = broken_fmus.truncated_binaries(CONTROLLER_FMU_PATH, tmp_path / "cut-controller.fmu")
    line = _one_line(sleigh(*TURN, "--engine", "native", SLEIGH_CTRL_FMU=str(cut)))
    assert f"{cut} (binaries/linux64/SleighController.so) is truncated (" in line, line


def test_a_truncated_native_master_library_is_one_line_exit_2(tmp_path):
    library = ROOT / "harness" / "data" / "sleigh_master.so"
    cut = tmp_path / "sleigh_master.so"
    cut.write_bytes(library.read_bytes()[:library.stat().st_size // 2])
    line = _one_line(sleigh(*TURN, "--engine", "native", SLEIGH_MASTER_LIB=str(cut)))
    assert line.startswith(f"sleigh turn: error: the shared library {cut} is truncated ("), line


@pytest.mark.parametrize("master", ["harness", "fmpy", "libcosim", "all"])
def test_an_ssp_component_with_a_truncated_library_is_one_line_exit_2(tmp_path, master):
    """fmpy and libcosim unpack the archive themselves: the check runs before any master."""
    cut = broken_fmus.truncated_binaries(CONTROLLER_FMU_PATH, tmp_path / "SleighController.fmu")
    ssp = broken_fmus.ssp_with(SSP_PATH, tmp_path / "cut.ssp", "resources/SleighController.fmu", cut)
    line = _one_line(sleigh("system", "--ssp", str(ssp), "--master", master, "--json"))
    assert f"{ssp} (resources/SleighController.fmu) (binaries/linux64/SleighController.so) " \
           "is truncated (" in line, line


def test_the_check_passes_whole_libraries_and_unknown_formats_and_refuses_another_machine(tmp_path):
    check_library(ROOT / "harness" / "data" / "sleigh_master.so", PlantError)
    text = tmp_path / "notes.so"
    text.write_bytes(b"not a library")
    check_library(text, PlantError)  # left to the loader, which says so without a signal
    other = tmp_path / "other.so"
    data = bytearray((ROOT / "harness" / "data" / "sleigh_master.so").read_bytes())
    data[18:20] = (183).to_bytes(2, "little")  # e_machine: AArch64
    other.write_bytes(bytes(data))
    with pytest.raises(PlantError, match=r"other.so is built for another machine .*machine 183"):
        check_library(other, PlantError)
    cut = tmp_path / "cut.so"
    cut.write_bytes(bytes(data[:40]))
    with pytest.raises(PlantError, match="shorter than its ELF header"):
        check_library(cut, PlantError)
