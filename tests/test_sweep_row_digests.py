"""``sweep --resume`` refuses rows edited by hand (real ``sleigh sweep`` processes): each row
of the CSV has its digest in the provenance file, each row of a killed sweep's journal
carries its own, and a row whose digest differs is refused with its file and line, exit 2,
the files left as they were."""
from __future__ import annotations

import json
import signal
from pathlib import Path

import pytest

from helpers.processes import data_lines, environment, kill_session, sleigh, start, wait_until

GRID = ["--amplitude", "1:3:3", "--omega", "1,2"]
LONG_GRID = ["--amplitude", "0.5:30:120", "--omega", "0.5:10:40"]  # 4800 points: ~5 s, never finished


def _one_error_line(proc) -> str:
    lines = [line for line in proc.stderr.strip().splitlines()
             if not line.startswith("sleigh: note: took over the stale lock")]  # after SIGKILL
    assert proc.returncode == 2 and len(lines) == 1, (proc.returncode, proc.stderr)
    assert lines[0].startswith("sleigh sweep: error: ")
    return lines[0]


def _resume(tmp_path: Path, grid=GRID):
    return sleigh("sweep", *grid, "--out", "out", "--resume", "--workers", "1", cwd=tmp_path)


@pytest.fixture
def complete(tmp_path) -> Path:
    done = sleigh("sweep", *GRID, "--out", "out", "--workers", "1", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return tmp_path / "out" / "sweep.csv"


def _replace_field(text: str, number: int, column: int, value: str) -> str:
    lines = text.splitlines(keepends=True)
    fields = lines[number - 1].rstrip("\n").split(",")
    fields[column] = value
    lines[number - 1] = ",".join(fields) + "\n"
    return "".join(lines)


def test_resume_refuses_a_hand_edited_row_of_the_csv_naming_its_line(tmp_path, complete):
    good = complete.read_text()
    provenance = (complete.parent / "sweep.csv.provenance.json").read_bytes()
    edits = {"u0 changed": _replace_field(good, 5, 2, "0.123"),
             "converged flipped": _replace_field(good, 5, 8, "false")}
    for what, edited in edits.items():
        assert edited != good, what
        complete.write_text(edited)
        line = _one_error_line(_resume(tmp_path))
        assert "out/sweep.csv line 5 (A = 2.0, Omega = 2.0) is not the row the sweep wrote" in line, (what, line)
        assert complete.read_text() == edited, what  # refused: nothing rewritten
        assert (complete.parent / "sweep.csv.provenance.json").read_bytes() == provenance


def test_resume_refuses_a_row_added_by_hand_and_recomputes_a_deleted_one(tmp_path, complete):
    good = complete.read_text()
    lines = good.splitlines(keepends=True)
    # Line 4 (A = 2.0, Omega = 1.0) deleted: the sweep recomputes it, byte for byte.
    complete.write_text("".join(lines[:3] + lines[4:]))
    proc = sleigh("sweep", *GRID, "--out", "out", "--resume", "--workers", "1", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["computed"] == 1 and complete.read_text() == good
    # A row the sweep never wrote (no digest for its point: zeros) is refused.
    path = complete.parent / "sweep.csv.provenance.json"
    record = json.loads(path.read_text())
    path.write_text(json.dumps(dict(record, row_digests="00" * 8 + record["row_digests"][16:])))
    line = _one_error_line(_resume(tmp_path))
    assert "out/sweep.csv line 2 holds a row of A = 1.0, Omega = 1.0 that the sweep did not write" in line


def test_resume_refuses_an_old_folder_without_row_digests(tmp_path, complete):
    path = complete.parent / "sweep.csv.provenance.json"
    record = json.loads(path.read_text())
    del record["row_digests"]
    path.write_text(json.dumps(dict(record, format="sleigh-sweep-provenance/1")))
    line = _one_error_line(_resume(tmp_path))
    assert "written by an older sleigh, without row digests" in line and "--overwrite" in line
    path.write_text(json.dumps(dict(record)))  # the current format without its digests
    line = _one_error_line(_resume(tmp_path))
    assert "row_digests missing or damaged" in line, line


def test_resume_refuses_a_hand_edited_row_of_a_killed_sweeps_journal(tmp_path):
    """A sweep interrupted by SIGKILL keeps its journal; a row edited there is refused."""
    proc = start("sweep", *LONG_GRID, "--out", "out", "--workers", "1", cwd=tmp_path,
                 env=environment(tmp_path))
    journal = tmp_path / "out" / "sweep.csv.partial"
    try:
        assert wait_until(lambda: data_lines(journal) >= 5, 60), proc.stderr
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=30)
    finally:
        kill_session(proc.pid)
    lines = journal.read_text().splitlines(keepends=True)
    assert lines[0].startswith("# sleigh-sweep-journal ")
    digest, row = lines[3].split(",", 1)  # line 4: the second row
    fields = row.rstrip("\n").split(",")
    fields[3] = repr(float(fields[3]) + 1e-9)  # vnet, a little off
    lines[3] = digest + "," + ",".join(fields) + "\n"
    edited = "".join(lines)
    journal.write_text(edited)
    line = _one_error_line(_resume(tmp_path, LONG_GRID))
    assert "out/sweep.csv.partial line 4 (A = 0.5, Omega = " in line and "is not the row the sweep wrote" in line
    assert journal.read_text() == edited and not (tmp_path / "out" / "sweep.csv").exists()


def test_resume_refuses_a_hand_edited_row_of_an_interrupted_sweeps_csv(tmp_path):
    """SIGINT saves the finished rows into the CSV; a row flipped to not converged there is
    refused by the next --resume."""
    proc = start("sweep", *LONG_GRID, "--out", "out", "--workers", "1", cwd=tmp_path,
                 env=environment(tmp_path))
    journal, csv = tmp_path / "out" / "sweep.csv.partial", tmp_path / "out" / "sweep.csv"
    try:
        assert wait_until(lambda: data_lines(journal) >= 5, 60), proc.stderr
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        kill_session(proc.pid)
    assert proc.returncode == 130, err
    text = csv.read_text()
    edited = text.replace(",true\n", ",false\n", 1)
    number = text[:text.index(",true\n")].count("\n") + 1
    csv.write_text(edited)
    line = _one_error_line(_resume(tmp_path, LONG_GRID))
    assert f"out/sweep.csv line {number} (A = " in line and "is not the row the sweep wrote" in line, line
    assert csv.read_text() == edited
