"""A sweep holds no rows in memory (issue 13: memory flat to 100k points): the rows live in
the CSV and the journal, a per-point index says where, and the grid-order CSV is copied
from there a row at a time."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import pytest

from harness.sweeps import storage
from harness.sweeps.merge import RowIndex
from harness.sweeps.rows import CSV_HEADER, SweepRow
from harness.sweeps.spec import SweepGrid
from helpers.paths import FMU_PATH, ROOT
from helpers.sweep_memory import synthetic_row_or_nan

#: Growth of the peak resident set from a 1k-point to a 100k-point merge that a sweep
#: holding its rows cannot meet: the rows alone took ~0.85 kB a point (85 MB at 100k),
#: the index takes 13 bytes a point.
FLAT_MIB = 8.0


def _merge(points_a: int, folder) -> dict:
    folder.mkdir()
    done = subprocess.run([sys.executable, "-m", "helpers.sweep_memory", str(FMU_PATH),
                           str(points_a), "100", str(folder)], cwd=ROOT / "tests",
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.skipif(os.environ.get("SLEIGH_SANITIZED") == "1",
                    reason="AddressSanitizer's quarantine keeps freed memory resident: the peak "
                           "measures the sanitizer, not the sweep")
def test_a_100k_point_merge_runs_in_flat_memory_and_writes_every_row_in_grid_order(tmp_path):
    small, large = _merge(10, tmp_path / "small"), _merge(1000, tmp_path / "large")
    growth = {run["points"]: run["peak_after_mib"] - run["peak_before_mib"] for run in (small, large)}
    print(f"peak growth of the merge: {growth} MiB")
    assert large["computed"] == 0 and large["resumed"] == 100_000
    assert large["failed"] == len(range(0, 100_000, 11))
    assert growth[100_000] - growth[1_000] < FLAT_MIB, growth
    grid = SweepGrid(tuple(0.01 + i * 1e-3 for i in range(1000)),
                     tuple(15.0 + j * 1e-2 for j in range(100)))
    with open(tmp_path / "large" / "sweep.csv") as stream:
        assert stream.readline() == CSV_HEADER
        for index, line in enumerate(stream):
            assert line == synthetic_row_or_nan(grid, index).csv_line(), index
    assert index == grid.size - 1
    assert not storage.journal_path(tmp_path / "large" / "sweep.csv").exists()


def _grid() -> SweepGrid:
    return SweepGrid((1.0, 2.0, 3.0), (0.5, 1.5))


def test_the_index_refuses_a_journal_row_that_differs_from_the_csv(tmp_path):
    grid = _grid()
    csv, journal = tmp_path / "sweep.csv", tmp_path / "sweep.csv.partial"
    csv.write_text(CSV_HEADER + synthetic_row_or_nan(grid, 0).csv_line())
    other = synthetic_row_or_nan(grid, 1)
    changed = SweepRow(*grid.point(0), *(getattr(other, n) for n in
                                         ("u0", "vnet", "C_u", "C_w", "periods", "max_multiplier",
                                          "converged")))
    journal.write_text(storage.JOURNAL_MARK + "{}\n" + CSV_HEADER + storage.journal_line(changed))
    index = RowIndex(grid)
    index.read_csv(csv)
    with pytest.raises(Exception, match=r"sweep.csv.partial line 3 gives A = 1.0, Omega = 0.5 "
                                        r"other values than sweep.csv"):
        index.read_journal(journal)


def test_a_row_in_both_files_with_equal_values_is_kept_once_even_when_nan(tmp_path):
    grid = _grid()
    csv, journal = tmp_path / "sweep.csv", tmp_path / "sweep.csv.partial"
    rows = [synthetic_row_or_nan(grid, i) for i in range(grid.size)]
    assert not rows[0].converged and math.isnan(rows[0].u0)  # index 0: a failed point
    csv.write_text(CSV_HEADER + rows[0].csv_line() + rows[1].csv_line())
    journal.write_text(storage.JOURNAL_MARK + "{}\n" + CSV_HEADER
                       + "".join(storage.journal_line(r) for r in reversed(rows)))
    index = RowIndex(grid)
    index.read_csv(csv)
    index.read_journal(journal)
    assert index.count == grid.size and index.failed == 1
    index.write_csv(csv)
    assert csv.read_text() == CSV_HEADER + "".join(r.csv_line() for r in rows)


def test_a_resumed_csv_is_rewritten_as_the_sweep_writes_it_only_when_it_must_be(tmp_path):
    grid = _grid()
    csv = tmp_path / "sweep.csv"
    rows = [synthetic_row_or_nan(grid, i) for i in range(grid.size)]
    lines = [r.csv_line() for r in rows]
    csv.write_text(CSV_HEADER + "".join(lines))
    index = RowIndex(grid)
    index.read_csv(csv)
    assert index.complete_csv()
    lines[3] = lines[3].replace("2.0,1.5,", "2.00,1.5e0,", 1)  # the same numbers, other text
    csv.write_text(CSV_HEADER + "".join(lines))
    index = RowIndex(grid)
    index.read_csv(csv)
    assert not index.complete_csv()
    index.write_csv(csv)
    assert csv.read_text() == CSV_HEADER + "".join(r.csv_line() for r in rows)


def test_a_batch_cut_by_an_interrupt_is_written_whole_when_the_journal_closes(tmp_path, monkeypatch):
    """A signal's exception can stop ``os.pwrite`` after part of a batch: the rows the sweep
    counted must still all be in the journal (the save reads them from there)."""
    grid = _grid()
    path = tmp_path / "sweep.csv.partial"
    journal = storage.Journal(path, {"format": "test"}, fresh=True)
    journal.append([synthetic_row_or_nan(grid, 0)])
    real_pwrite, calls = os.pwrite, []

    def cut_pwrite(fd, data, offset):
        calls.append(len(data))
        if len(calls) == 1:
            real_pwrite(fd, bytes(data[:len(data) // 2]), offset)
            raise KeyboardInterrupt
        return real_pwrite(fd, data, offset)

    monkeypatch.setattr(os, "pwrite", cut_pwrite)
    batch = [synthetic_row_or_nan(grid, i) for i in (1, 2, 3)]
    with pytest.raises(KeyboardInterrupt):
        journal.append(batch)
    journal.close()
    _, rows = storage.read_journal(path, set(grid.points))
    assert sorted(rows) == sorted(grid.point(i) for i in (0, 1, 2, 3))
    assert path.read_text().endswith("".join(storage.journal_line(r) for r in batch))
