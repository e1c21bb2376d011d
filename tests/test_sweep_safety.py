"""Issue 9, items 1-4: a sweep never loses or mixes results (real ``sleigh sweep``
processes, a real second sweep into the same folder, real FMU copies)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
from pathlib import Path

import pytest

from helpers.paths import FMU3_PATH, FMU_PATH
from helpers.processes import data_lines, rewrite_fmu, sleigh, start, wait_until

GRID = ["--amplitude", "1:3:3", "--omega", "1,2"]


def _one_error_line(proc: subprocess.CompletedProcess) -> str:
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, (proc.returncode, proc.stderr)
    assert lines[0].startswith("sleigh sweep: error: ")
    return lines[0]


@pytest.fixture
def complete(tmp_path) -> Path:
    """A folder with a complete 6-point sweep.csv."""
    done = sleigh("sweep", *GRID, "--out", "out", "--workers", "1", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return tmp_path / "out" / "sweep.csv"


def test_resume_with_another_grid_keeps_every_row(tmp_path, complete):
    before = complete.read_bytes()
    proc = sleigh("sweep", "--amplitude", "1:5:5", "--omega", "1", "--out", "out", "--resume",
                  "--workers", "1", cwd=tmp_path)
    line = _one_error_line(proc)
    assert "refuses to mix" in line and "grid.amplitudes is 5 values 1.0..5.0 here but 3 values" in line
    assert complete.read_bytes() == before  # was: 7 of 3660 lines left, exit 0


def test_plain_sweep_never_truncates_and_a_failed_overwrite_keeps_the_old_file(tmp_path, complete):
    before = complete.read_bytes()
    proc = sleigh("sweep", *GRID, "--out", "out", "--workers", "1", cwd=tmp_path)
    assert "exists; pass --resume to continue it or --overwrite" in _one_error_line(proc)
    assert complete.read_bytes() == before
    other_guid = rewrite_fmu(FMU_PATH, tmp_path / "other-guid.fmu",
                             guid="{00000000-0000-0000-0000-000000000000}")
    proc = sleigh("sweep", *GRID, "--out", "out", "--workers", "1", "--overwrite",
                  "--fmu", str(other_guid), cwd=tmp_path)
    assert "Traceback" not in proc.stderr
    _one_error_line(proc)
    assert complete.read_bytes() == before  # was: truncated first, then three tracebacks
    assert sorted(p.name for p in complete.parent.iterdir()) == [
        "sweep.csv", "sweep.csv.provenance.json", "sweep.png"]
    # --overwrite with a working FMU replaces it (same values: same bytes).
    proc = sleigh("sweep", *GRID, "--out", "out", "--workers", "1", "--overwrite", cwd=tmp_path)
    assert proc.returncode == 0 and complete.read_bytes() == before


def test_a_second_sweep_into_the_same_folder_is_refused(tmp_path):
    long_grid = ["--amplitude", "0.5:30:60", "--omega", "0.5:10:20"]  # 1200 points, a few s
    first = start("sweep", *long_grid, "--out", "out", "--workers", "1", "--json", cwd=tmp_path)
    try:
        lock = tmp_path / "out" / "sweep.csv.lock"
        journal = tmp_path / "out" / "sweep.csv.partial"
        assert wait_until(lambda: data_lines(journal) > 0, 60)
        holder = json.loads(lock.read_text())
        assert holder["pid"] == first.pid
        # Stopped (alive, holding the lock) while the others try: a fast sweep must not end
        # before they have run.
        os.kill(first.pid, signal.SIGSTOP)
        try:
            for extra in ([], ["--resume"], ["--overwrite"]):
                second = sleigh("sweep", *long_grid, "--out", "out", "--workers", "1", *extra,
                                cwd=tmp_path)
                line = _one_error_line(second)
                assert f"in use by another sweep (pid {first.pid} on" in line, line
        finally:
            os.kill(first.pid, signal.SIGCONT)
        out, err = first.communicate(timeout=120)
    finally:
        if first.poll() is None:
            first.kill()
    assert first.returncode == 0, err
    assert json.loads(out)["computed"] == 1200 and json.loads(out)["converged"] == 1200
    csv = tmp_path / "out" / "sweep.csv"
    assert data_lines(csv) == 1200  # was: both exit 0 and one's rows vanish
    assert not lock.exists() and not journal.exists()


def test_a_stale_lock_is_taken_over(tmp_path):
    (tmp_path / "out").mkdir()
    dead = subprocess.Popen(["true"])
    dead.wait()
    (tmp_path / "out" / "sweep.csv.lock").write_text(
        json.dumps({"pid": dead.pid, "host": os.uname().nodename, "started": "then", "argv": []}))
    proc = sleigh("sweep", *GRID, "--out", "out", "--workers", "1", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "took over the stale lock" in proc.stderr and f"pid {dead.pid}" in proc.stderr
    assert data_lines(tmp_path / "out" / "sweep.csv") == 6


def _edit(csv: Path, number: int, **values: str) -> None:
    """Line ``number`` (1-based, header = 1) of ``csv`` with some columns replaced."""
    lines = csv.read_text().splitlines(keepends=True)
    header = lines[0].strip().split(",")
    fields = lines[number - 1].strip().split(",")
    for name, value in values.items():
        fields[header.index(name)] = value
    lines[number - 1] = ",".join(fields) + "\n"
    csv.write_text("".join(lines))


def test_resume_refuses_duplicate_and_non_finite_converged_rows(tmp_path, complete):
    good = complete.read_text()
    lines = good.splitlines(keepends=True)
    # A duplicate (A, Omega) with other values, appended as line 8.
    fields = lines[2].strip().split(",")
    fields[2], fields[3] = "999.0", "-42.0"
    complete.write_text(good + ",".join(fields) + "\n")
    line = _one_error_line(sleigh("sweep", *GRID, "--out", "out", "--resume", "--workers", "1",
                                  cwd=tmp_path))
    assert "line 8 repeats A = 1.0, Omega = 2.0 of line 3" in line, line
    assert "999.0" in complete.read_text()  # refused, nothing rewritten
    # A converged row whose values are NaN / inf.
    for column, value in (("u0", "nan"), ("vnet", "inf"), ("max_multiplier", "-inf")):
        complete.write_text(good)
        _edit(complete, 4, **{column: value})
        line = _one_error_line(sleigh("sweep", *GRID, "--out", "out", "--resume", "--workers", "1",
                                      cwd=tmp_path))
        assert f"line 4: a converged row with {column} = {float(value)!r}" in line, line


def test_resume_refuses_another_fmu(tmp_path, complete):
    before = complete.read_bytes()
    perturbed = rewrite_fmu(FMU_PATH, tmp_path / "perturbed.fmu", comment="another build")
    for fmu, difference in ((perturbed, "fmu_sha256 is"), (FMU3_PATH, "fmu_sha256 is")):
        proc = sleigh("sweep", *GRID, "--out", "out", "--resume", "--workers", "1",
                      "--fmu", str(fmu), cwd=tmp_path)
        line = _one_error_line(proc)
        assert "refuses to mix results: " + difference in line and "in the file" in line, line
    assert complete.read_bytes() == before
    record = json.loads((complete.parent / "sweep.csv.provenance.json").read_text())
    assert set(record) == {"format", "fmu_sha256", "fmi_version", "parameters", "tolerances",
                           "shooting", "grid", "harness_version", "row_digests"}
    # The same FMU resumes (nothing to compute, nothing changed).
    proc = sleigh("sweep", *GRID, "--out", "out", "--resume", "--workers", "1",
                  "--fmu", str(FMU_PATH), cwd=tmp_path)
    assert proc.returncode == 0 and complete.read_bytes() == before
