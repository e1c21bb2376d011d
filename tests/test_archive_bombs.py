"""Zip bombs in SSP archives and FMUs: refused from the central directory before a byte is
inflated (one line, exit 2, bounded memory, nothing unpacked), and while inflating when a
header lies.  Caps: harness.defaults.MAX_ARCHIVE_* (16 MiB an XML entry, 256 MiB an entry,
512 MiB an archive)."""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from harness.cli import main
from harness.errors import PlantError, SspError
from harness.fmu.archive import check_archive, safe_extract
from helpers import archives
from helpers.processes import SLEIGH, environment

MIB = archives.MIB
#: Peak resident memory [kB] of a refused command: the interpreter with numpy and fmpy
#: (~45 MB measured); reading the 256 MiB SSD as before takes it past 300 MB.
MEMORY_BOUND_KB = 150_000


#: Runs ``sleigh ARGS`` from a small interpreter and prints its exit status and peak RSS.
#: Linux counts in a child's ru_maxrss the resident size of the process it was forked from
#: (the memory it shares until exec), so a child forked from the test process itself would
#: report at least the test process's size; forked from this small parent it reports its own.
_MEASURE = """\
import os, subprocess, sys
child = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
err = child.stderr.read()
_, status, usage = os.wait4(child.pid, 0)
sys.stderr.buffer.write(err)
print(os.waitstatus_to_exitcode(status), usage.ru_maxrss)
"""


def _run_measured(args: list[str], cwd: Path) -> tuple[int, str, int, float]:
    """(exit status, stderr, peak RSS [kB], seconds) of ``sleigh ARGS``."""
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-c", _MEASURE, *SLEIGH, *args], cwd=cwd,
                          env=environment(cwd), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    status, rss = (int(word) for word in done.stdout.split())
    return status, done.stderr, rss, time.monotonic() - start


def _check_memory(rss: int) -> None:
    # Under ./build.sh sanitize the interpreter runs with ASan's allocator and quarantine
    # (PYTHONMALLOC=malloc), whose resident memory says nothing about the archive's.
    if not os.environ.get("SLEIGH_SANITIZED"):
        assert rss < MEMORY_BOUND_KB, rss


def test_an_ssd_bomb_is_refused_with_bounded_memory(tmp_path):
    ssp = archives.bomb_ssd_ssp(tmp_path / "bomb.ssp", 256 * MIB)
    assert ssp.stat().st_size < 2 * MIB
    status, err, rss, seconds = _run_measured(
        ["system", "--ssp", str(ssp), "--master", "harness"], tmp_path)
    assert status == 2
    assert err.splitlines() == [f"sleigh system: error: {ssp}: entry 'SystemStructure.ssd' "
                                "inflates to 256 MiB, more than the cap 16 MiB"]
    _check_memory(rss)
    assert seconds < 20
    assert list((tmp_path / "scratch").iterdir()) == []


def test_an_fmu_bomb_is_refused_before_unpacking(tmp_path):
    """A plant FMU with a 300 MiB documentation entry (0.3 MB deflated): before, every
    plant opened unpacked it into the temporary folder and the run went on (exit 0)."""
    fmu = archives.bomb_fmu(tmp_path / "bomb.fmu", 300 * MIB, entry="documentation/bomb.bin")
    status, err, rss, seconds = _run_measured(
        ["turn", "--fmu", str(fmu), "--engine", "python", "--duration", "20", "--turn-time", "10"], tmp_path)
    assert status == 2
    assert err.splitlines() == [f"sleigh turn: error: {fmu}: entry 'documentation/bomb.bin' "
                                "inflates to 300 MiB, more than the cap 256 MiB"]
    _check_memory(rss)
    assert list((tmp_path / "scratch").iterdir()) == []


@pytest.mark.parametrize("master", ["harness", "fmpy", "libcosim", "all"])
def test_an_fmu_bomb_inside_an_ssp_is_refused_for_every_master(master, tmp_path, monkeypatch,
                                                               capsys):
    """fmpy and libcosim unpack the component FMUs themselves: the archive's FMUs are
    checked before either sees it."""
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    monkeypatch.setenv("TMPDIR", str(scratch))
    fmu = archives.bomb_fmu(tmp_path / "bomb.fmu", 300 * MIB, entry="documentation/bomb.bin")
    ssp = archives.ssp_with_bomb_component(tmp_path / "bomb.ssp", fmu)
    status = main(["system", "--ssp", str(ssp), "--master", master])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: resources/ChaplyginSleigh.fmu: entry "
                   "'documentation/bomb.bin' inflates to 300 MiB, more than the cap 256 MiB"]
    assert list(scratch.iterdir()) == []


def test_the_total_is_capped(tmp_path):
    """Three entries of 200 MiB, each under the entry cap, 600 MiB together."""
    fmu = archives.bomb_fmu(tmp_path / "a.fmu", 200 * MIB, entry="documentation/a.bin")
    stream, crc = archives._deflated_zeros(200 * MIB)
    import zipfile
    with zipfile.ZipFile(fmu, "a") as archive:
        for name in ("documentation/b.bin", "documentation/c.bin"):
            archives._raw_entry(archive, name, stream, crc, 200 * MIB)
    with pytest.raises(PlantError, match=r"the entries inflate to more than the cap 512 MiB"):
        check_archive(fmu, PlantError)


@pytest.mark.parametrize("what", ["ssd", "binary"])
def test_a_lying_header_is_caught_while_inflating(what, tmp_path):
    """The headers claim 1 kB, the stream inflates to 64 MiB: the reader stops at the
    declared size and the entry is refused; safe_extract leaves nothing behind."""
    if what == "ssd":
        archive = archives.bomb_ssd_ssp(tmp_path / "lying.ssp", 64 * MIB, declared_size=1024)
        entry = "SystemStructure.ssd"
    else:
        archive = archives.bomb_fmu(tmp_path / "lying.fmu", 64 * MIB, declared_size=1024)
        entry = "binaries/linux64/ChaplyginSleigh.so"
    assert (entry, 1024) in archives.central_directory_sizes(archive)
    check_archive(archive, SspError, verify=False)  # the central directory looks fine
    with pytest.raises(SspError, match=rf"entry '{entry}' is corrupt or inflates past its "
                                       r"declared size"):
        check_archive(archive, SspError)
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(SspError, match="inflates past its declared size"):
        safe_extract(archive, out, SspError)
    assert [p for p in out.rglob("*") if p.is_file()] == []
