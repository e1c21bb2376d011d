"""Where each grid point's row is on disk, and the grid-order CSV written from there.

A sweep keeps no rows in memory: its rows are in the CSV it continues and in its journal
(:mod:`harness.sweeps.storage`).  A :class:`RowIndex` holds, per grid point, which of the
two files has its row, at which byte offset and of which length -- 12 bytes a point, so a
sweep of 100k points holds 1.2 MB however large its rows -- and :meth:`RowIndex.write_csv`
copies the rows into a new CSV in grid order, a row at a time.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import SweepError
from . import storage
from .rows import CSV_HEADER, SweepRow
from .spec import SweepGrid

__all__ = ["RowIndex", "CSV_SOURCE", "JOURNAL_SOURCE"]

#: Sources of a row: the CSV being continued, or the journal of this (or a killed) sweep.
CSV_SOURCE, JOURNAL_SOURCE = 0, 1
#: Bytes per buffered write of the merged CSV.
WRITE_BUFFER = 1 << 20


class RowIndex:
    """Per grid point (grid order): the source file of its row (-1: none yet), the row's
    byte offset and length, and whether it converged."""

    def __init__(self, grid: SweepGrid) -> None:
        self.grid = grid
        self.source = np.full(grid.size, -1, dtype=np.int8)
        self.offset = np.zeros(grid.size, dtype=np.int64)
        self.length = np.zeros(grid.size, dtype=np.uint16)
        self.converged = np.zeros(grid.size, dtype=bool)
        self.paths: dict[int, Path] = {}
        #: True while every row is from the CSV, in grid order and written as the sweep
        #: writes it (then a resumed, complete CSV needs no rewrite).
        self.csv_canonical = True
        #: Rows this process wrote to the journal (:meth:`add_written`): their line is the
        #: canonical one and its digest is known, so :meth:`write_csv` copies them as they are.
        self.written = np.zeros(grid.size, dtype=bool)
        self.digests = np.zeros((grid.size, storage.DIGEST_SIZE), dtype=np.uint8)

    @property
    def count(self) -> int:
        return int(np.count_nonzero(self.source >= 0))

    @property
    def failed(self) -> int:
        return int(np.count_nonzero((self.source >= 0) & ~self.converged))

    def missing(self) -> np.ndarray:
        """Grid indices of the points without a row, ascending."""
        return np.flatnonzero(self.source < 0)

    def _line(self, index: int, descriptors: dict[int, int]) -> bytes:
        """The row of grid point ``index`` as it is in its file (``descriptors``: the files
        opened so far, by source, opened here when needed)."""
        source = int(self.source[index])
        if source not in descriptors:
            descriptors[source] = os.open(self.paths[source], os.O_RDONLY)
        return os.pread(descriptors[source], int(self.length[index]), int(self.offset[index]))

    def _line_number(self, index: int) -> int:
        """1-based line number of the row of grid point ``index`` (error messages only)."""
        path, end = self.paths[int(self.source[index])], int(self.offset[index])
        with open(path, "rb") as stream:
            return stream.read(end).count(b"\n") + 1

    def read_csv(self, path: Path, digests: np.ndarray | None = None) -> None:
        """Index the rows of the sweep CSV ``path`` (checked: see :func:`storage.checked_lines`;
        with ``digests``, the ``row_digests`` of its provenance, each row's digest too)."""
        with storage.open_csv(path) as opened:
            if opened is not None:
                self._read(path, CSV_SOURCE, *opened, first_line=2, digests=digests)

    def read_journal(self, path: Path, record: dict | None = None) -> dict | None:
        """Index the rows of the journal ``path`` (each row's digest checked; a row also in
        the CSV must equal it there), after checking its provenance against ``record`` if
        given; returns the journal's provenance (None for a journal without rows)."""
        with storage.open_journal(path) as opened:
            if opened is None:
                return None
            found, stream, offset = opened
            if record is not None:
                storage.check_provenance(record, found, path)
            self._read(path, JOURNAL_SOURCE, stream, offset, first_line=3)
            return found

    def _read(self, path: Path, source: int, stream, offset: int, *, first_line: int,
              digests: np.ndarray | None = None) -> None:
        self.paths[source] = path
        descriptors: dict[int, int] = {}
        try:
            self._read_lines(path, source, stream, offset, first_line, descriptors, digests)
        finally:
            for fd in descriptors.values():
                os.close(fd)

    def _read_lines(self, path: Path, source: int, stream, offset: int, first_line: int,
                    descriptors: dict[int, int], digests: np.ndarray | None) -> None:
        previous = -1
        for number, at, raw, row in storage.checked_lines(path, stream, first_line, offset,
                                                          digested=source == JOURNAL_SOURCE):
            index = self.grid.index(row.key)
            if index is None:
                raise storage.not_in_grid(path, number, row)
            if len(raw) > np.iinfo(self.length.dtype).max:  # a row the sweep wrote is ~150 bytes
                raise SweepError(f"{path} line {number} is too long for a sweep row")
            held = int(self.source[index])
            if held == source:
                raise storage.repeated(path, number, row, self._line_number(index))
            if digests is not None:
                expected = digests[index].tobytes()
                if storage.row_digest(row.csv_line().encode()) != expected:
                    raise storage.edited(path, number, row, expected)
            if held >= 0 and self._line(index, descriptors) != raw:
                other = self.paths[held]
                raise SweepError(f"{path} line {number} gives A = {row.A!r}, Omega = "
                                 f"{row.forcing_frequency!r} other values than {other.name}")
            if source != CSV_SOURCE or index != previous + 1 or row.csv_line().encode() != raw:
                self.csv_canonical = False
            previous = index
            self.source[index], self.offset[index], self.length[index] = source, at, len(raw)
            self.converged[index] = row.converged

    def add_written(self, path: Path, rows, placed: list[tuple[int, int, bytes]]) -> None:
        """Index ``rows`` that this process has just written to the journal ``path``
        (:meth:`storage.Journal.append`'s ``placed``: each row's byte offset, length and
        digest), without reading them back."""
        self.paths[JOURNAL_SOURCE] = path
        for row, (at, length, digest) in zip(rows, placed):
            index = self.grid.index(row.key)
            if index is None or self.source[index] >= 0:  # never: the sweep's own points, once
                raise SweepError(f"{path}: the sweep wrote A = {row.A!r}, Omega = "
                                 f"{row.forcing_frequency!r} twice or off its grid")
            self.source[index], self.offset[index], self.length[index] = JOURNAL_SOURCE, at, length
            self.converged[index] = row.converged
            self.written[index] = True
            self.digests[index] = np.frombuffer(digest, dtype=np.uint8)

    def complete_csv(self) -> bool:
        """True if the CSV alone holds every point, in grid order, as a sweep writes it."""
        return self.csv_canonical and bool(np.all(self.source == CSV_SOURCE))

    def write_csv(self, path: Path,
                  before_replace: Callable[[np.ndarray], None] | None = None) -> None:
        """The indexed rows into ``path`` in grid order (through ``path.tmp``, fsynced, then
        renamed over ``path``; the sources are read before the rename, so ``path`` may be
        one of them), each row rewritten as the sweep writes it.  ``before_replace`` is
        called with the rows' digests (:func:`storage.row_digest`, one row of bytes per
        grid point, zeros where none) once ``path.tmp`` is complete, before the rename."""
        temporary = path.with_name(path.name + ".tmp")
        descriptors: dict[int, int] = {}
        digests = np.zeros((self.grid.size, storage.DIGEST_SIZE), dtype=np.uint8)
        try:
            out = open(temporary, "wb", buffering=WRITE_BUFFER)
            with out:
                out.write(CSV_HEADER.encode())
                for index in np.flatnonzero(self.source >= 0):
                    if self.written[index]:  # this process's own canonical line
                        out.write(self._line(int(index), descriptors))
                        digests[index] = self.digests[index]
                        continue
                    row = SweepRow.parse(self._line(int(index), descriptors).decode("ascii", "replace"))
                    if row is None:  # the file changed under the sweep
                        raise SweepError(f"{self.paths[int(self.source[index])]} changed while "
                                         "the sweep ran (a row is no longer where it was)")
                    line = row.csv_line().encode()
                    digests[index] = np.frombuffer(storage.row_digest(line), dtype=np.uint8)
                    out.write(line)
                out.flush()
                os.fsync(out.fileno())
            if before_replace is not None:
                before_replace(digests)
        except BaseException:
            temporary.unlink(missing_ok=True)
            raise
        finally:
            for fd in descriptors.values():
                os.close(fd)
        os.replace(temporary, path)
