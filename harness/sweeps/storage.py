"""Safe storage of a sweep: one sweep per CSV at a time (a lock file), a provenance sidecar
that ``--resume`` checks, an append-only journal of the rows of a running sweep, and an
atomic final rename, so that no existing result is ever truncated, shrunk or mixed.

Files beside ``DIR/sweep.csv`` (``P`` = the CSV's path):

``P.lock``
    Held (``flock``, exclusive, non-blocking) by the running sweep and removed when it
    ends.  Its content is one JSON object ``{"pid", "host", "started", "argv"}`` naming the
    holder.  The kernel releases an ``flock`` when its holder dies, so a lock file left by a
    killed sweep is *stale*: the next sweep takes it over (and says so in the log).
    (:mod:`harness.sweeps.lock`.)
``P.provenance.json``
    What the rows of ``P`` were computed with (:func:`provenance`): the FMU's sha256 and
    FMI version, the sleigh parameters, the integrator tolerances, the shooting settings,
    the grid (sizes, ends and sha256 of its exact values) and the harness version.
    Written with ``P``; ``--resume`` refuses to mix rows of another provenance and names
    the first difference in one line.  Its ``row_digests`` hold the :func:`row_digest` of
    each grid point's row in ``P`` (grid order, 8 bytes a point as hex, zeros for a point
    without a row): ``--resume`` refuses a row whose digest differs (edited by hand, or
    damaged) or a row of a point without one, naming the line (:mod:`harness.sweeps.digests`).
``P.partial``
    The journal of a running sweep: one line ``# sleigh-sweep-journal {provenance}``, the
    CSV header, then every row as it finishes (flushed), each as :func:`journal_line`: the
    hex :func:`row_digest` of the row, a comma, the row as in ``P``.  On every exit the
    sweep merges the journal into ``P`` (written to ``P.tmp`` and renamed) and removes it;
    after a SIGKILL it stays, and ``--resume`` continues from it (refusing a row whose
    digest differs).
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
from dataclasses import asdict
from pathlib import Path
from typing import BinaryIO, Container, Iterable, Iterator

from ..errors import SweepError
from ..fileio import atomic_write_text
from .digests import (DIGEST_HEX, DIGEST_SIZE, edited, journal_line, row_digest, row_digests,
                      with_row_digests)
from .lock import SweepLock, lock_path
from .rows import CSV_HEADER, SweepRow

__all__ = ["SweepLock", "provenance", "provenance_difference", "fmu_sha256", "harness_version",
           "checked_lines", "open_csv", "open_journal", "read_csv_rows", "read_journal", "Journal", "write_atomically", "lock_path", "journal_path",
           "provenance_path", "PROVENANCE_FORMAT", "JOURNAL_MARK",
           # the row digests (harness.sweeps.digests), part of the format
           "DIGEST_SIZE", "edited", "journal_line", "row_digest", "row_digests", "with_row_digests"]

#: 2: rows carry digests (issue 18, item 6); a folder of format 1 cannot be checked.
PROVENANCE_FORMAT = "sleigh-sweep-provenance/2"
JOURNAL_MARK = "# sleigh-sweep-journal "
#: Version of the shooting's convergence test (part of the provenance: rows found with
#: another test are not mixed).  2: scale-aware noise floor (issue 9, item 8).
SHOOTING_CONVERGENCE_TEST = 2


def journal_path(csv_path: Path) -> Path:
    return csv_path.with_name(csv_path.name + ".partial")


def provenance_path(csv_path: Path) -> Path:
    return csv_path.with_name(csv_path.name + ".provenance.json")


# -- provenance ------------------------------------------------------------------------------

def fmu_sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def harness_version() -> str:
    """The harness's version (:data:`harness.__version__`)."""
    from .. import __version__

    return __version__


def _values_sha256(values: Iterable[float]) -> str:
    return hashlib.sha256(",".join(repr(float(v)) for v in values).encode()).hexdigest()


def _axis(values: tuple[float, ...]) -> dict:
    return {"count": len(values), "first": values[0], "last": values[-1],
            "sha256": _values_sha256(values)}


def provenance(grid, *, fmu_sha: str, fmi_version: str, parameters, tolerances,
               shooting: dict) -> dict:
    """The provenance record of a sweep (see the module notes); JSON-ready."""
    return {
        "format": PROVENANCE_FORMAT,
        "fmu_sha256": fmu_sha,
        "fmi_version": fmi_version,
        "parameters": asdict(parameters),
        "tolerances": asdict(tolerances),
        "shooting": dict(shooting, convergence_test=SHOOTING_CONVERGENCE_TEST),
        "grid": {"amplitudes": _axis(grid.amplitudes), "omegas": _axis(grid.omegas)},
        "harness_version": harness_version(),
    }


def _short(value: object) -> str:
    if isinstance(value, str) and len(value) == 64:
        return value[:12] + "..."
    if isinstance(value, dict) and set(value) == {"count", "first", "last", "sha256"}:
        return f"{value['count']} values {value['first']!r}..{value['last']!r}"
    return json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else repr(value)


def provenance_difference(wanted: dict, found: dict) -> str | None:
    """None if ``found`` equals ``wanted``, else one phrase naming the first difference."""
    keys = ["format", "fmu_sha256", "fmi_version", "parameters", "tolerances", "shooting",
            "grid", "harness_version"]
    for key in keys:
        a, b = wanted.get(key), found.get(key)
        if a == b:
            continue
        if isinstance(a, dict) and isinstance(b, dict):
            for sub in sorted(set(a) | set(b)):
                if a.get(sub) != b.get(sub):
                    return f"{key}.{sub} is {_short(a.get(sub))} here but {_short(b.get(sub))} in the file"
        return f"{key} is {_short(a)} here but {_short(b)} in the file"
    return None


def read_provenance(path: Path) -> dict | None:
    try:
        text = path.read_text()
    except FileNotFoundError:
        return None
    try:
        value = json.loads(text)
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise SweepError(f"{path} is not a sweep provenance file (not JSON)") from None
    if not isinstance(value, dict):
        raise SweepError(f"{path} is not a sweep provenance file")
    return value


def check_provenance(wanted: dict, found: dict | None, source: Path) -> None:
    if found is None:
        raise SweepError(f"{source} has no provenance ({provenance_path(source).name} missing), "
                         "so --resume cannot check it; pass --overwrite to recompute")
    if found.get("format") == "sleigh-sweep-provenance/1":
        raise SweepError(f"{source} was written by an older sleigh, without row digests, so "
                         "--resume cannot check its rows; pass --overwrite to recompute")
    difference = provenance_difference(wanted, found)
    if difference is not None:
        raise SweepError(f"--resume refuses to mix results: {difference} ({source}); "
                         "pass --overwrite to recompute")


# -- reading rows strictly -----------------------------------------------------------------------

_MEASURES = ("u0", "vnet", "C_u", "C_w", "max_multiplier")


def checked_lines(path: Path, stream: BinaryIO, first_line: int, offset: int, *,
                  digested: bool = False) -> Iterator[tuple[int, int, bytes, SweepRow]]:
    """``(line number, byte offset, line, row)`` of each data line of the binary ``stream``
    of ``path``, read one at a time (``first_line``: the 1-based number of the first, at byte
    ``offset``).  ``digested``: lines of a journal (:func:`journal_line`), whose digest is
    checked; the offset and line given are then the row's, after the digest.

    A last line without its newline (a sweep killed mid-write) is dropped.  Raises
    SweepError naming the line for a malformed line, a converged row with a non-finite
    measure or a journal row whose digest differs; the grid and duplicates are the
    caller's (they need the grid).
    """
    number = first_line
    skip = DIGEST_HEX + 1 if digested else 0
    for whole in stream:
        if not whole.endswith(b"\n"):
            break  # only the last line can lack its newline
        raw = whole[skip:]
        try:
            row = SweepRow.parse(raw.decode("ascii"))
            digest = bytes.fromhex(whole[:DIGEST_HEX].decode("ascii")) if digested else b""
        except (UnicodeDecodeError, ValueError):
            row = None
        if row is None or (digested and whole[DIGEST_HEX:skip] != b","):
            text = whole.decode("ascii", errors="replace").strip()[:60]
            raise SweepError(f"{path} line {number} is not a sweep row: {text!r}")
        if row.converged:
            for name in _MEASURES:
                value = getattr(row, name)
                if not math.isfinite(value):
                    raise SweepError(f"{path} line {number}: a converged row with {name} = {value!r}")
        if digested and row_digest(row.csv_line().encode()) != digest:
            raise edited(path, number, row, digest)
        yield number, offset + skip, raw, row
        number += 1
        offset += len(whole)


def not_in_grid(path: Path, number: int, row: SweepRow) -> SweepError:
    return SweepError(f"{path} line {number}: A = {row.A!r}, Omega = {row.forcing_frequency!r} "
                      "is not a point of the grid")


def repeated(path: Path, number: int, row: SweepRow, first: int) -> SweepError:
    return SweepError(f"{path} line {number} repeats A = {row.A!r}, Omega = "
                      f"{row.forcing_frequency!r} of line {first}")


@contextlib.contextmanager
def open_csv(path: Path) -> Iterator[tuple[BinaryIO, int] | None]:
    """The CSV ``path`` as ``(binary stream at its first data line, that line's byte offset)``,
    or None if it is empty.  Raises SweepError if its header is not :data:`CSV_HEADER`."""
    with open(path, "rb") as stream:
        header = stream.readline()
        if not header:
            yield None
            return
        if header != CSV_HEADER.encode():
            shown = header.decode("ascii", errors="replace").strip()
            raise SweepError(f"{path} is not a sweep CSV (header {shown!r})")
        yield stream, len(header)


@contextlib.contextmanager
def open_journal(path: Path) -> Iterator[tuple[dict, BinaryIO, int] | None]:
    """A journal as ``(its provenance, binary stream at its first row, that row's byte
    offset)``, or None for a journal killed before it held a row.  Raises SweepError if
    ``path`` is not a journal."""
    with open(path, "rb") as stream:
        mark, header = stream.readline(), stream.readline()
        try:
            mark_text, header_text = mark.decode(), header.decode()
        except UnicodeDecodeError:
            raise SweepError(f"{path} is not a sweep journal (not text)") from None
        if not (mark_text.startswith(JOURNAL_MARK) and mark_text.endswith("\n")
                and header_text == CSV_HEADER):
            if not stream.read(1) and (not mark_text or JOURNAL_MARK.startswith(mark_text)
                                        or mark_text.startswith(JOURNAL_MARK)) \
                    and CSV_HEADER.startswith(header_text):
                yield None  # killed while writing its first lines: holds no row
                return
            raise SweepError(f"{path} is not a sweep journal")
        try:
            found = json.loads(mark_text[len(JOURNAL_MARK):])
        except json.JSONDecodeError:
            raise SweepError(f"{path} line 1 is not a journal's provenance") from None
        yield found, stream, len(mark) + len(header)


def _rows_by_point(path: Path, stream: BinaryIO, first_line: int, offset: int,
                   wanted: Container, digested: bool = False
                   ) -> dict[tuple[float, float], tuple[int, SweepRow]]:
    rows: dict[tuple[float, float], tuple[int, SweepRow]] = {}
    for number, _, _, row in checked_lines(path, stream, first_line, offset, digested=digested):
        if row.key not in wanted:
            raise not_in_grid(path, number, row)
        if row.key in rows:
            raise repeated(path, number, row, rows[row.key][0])
        rows[row.key] = (number, row)
    return rows


def read_csv_rows(path: Path, wanted: Container) -> dict[tuple[float, float], tuple[int, SweepRow]]:
    """The rows of a sweep CSV (checked as by :func:`checked_lines`, each in ``wanted`` and
    given once) by grid point, with their line numbers; all in memory (for small files)."""
    with open_csv(path) as opened:
        if opened is None:
            return {}
        stream, offset = opened
        return _rows_by_point(path, stream, 2, offset, wanted)


def read_journal(path: Path, wanted: Container) -> tuple[dict | None, dict]:
    """(provenance, rows) of a journal as :func:`read_csv_rows`; (None, {}) if it holds no row."""
    with open_journal(path) as opened:
        if opened is None:
            return None, {}
        found, stream, offset = opened
        return found, _rows_by_point(path, stream, 3, offset, wanted, digested=True)


# -- writing -------------------------------------------------------------------------------------

def write_atomically(path: Path, text: str) -> None:
    """``text`` into ``path`` through a temporary beside it, fsynced, then renamed over
    ``path`` (:func:`harness.fileio.atomic_write_text`, the one atomic writer)."""
    atomic_write_text(path, text)


class Journal:
    """The append-only journal of a running sweep (see the module notes).

    Each :meth:`append` is one batch of rows written with ``os.write``; a batch cut by an
    interrupt (the signal's exception can leave part of it written) is written again, whole,
    by :meth:`close`, so that every row counted by the sweep is in the journal.
    """

    def __init__(self, path: Path, record: dict, *, fresh: bool) -> None:
        self.path = path
        head = (JOURNAL_MARK + json.dumps(record, sort_keys=True) + "\n" + CSV_HEADER).encode()
        self._fd: int | None = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        #: Whether the file may extend past the last whole batch (opened, or a write cut).
        self._cut = True
        size = os.fstat(self._fd).st_size
        if fresh or size == 0:
            self._good = 0
            self._rewrite(head)
        else:
            # Continue it; a row cut mid-write by a kill is dropped (it was never read).
            data = os.pread(self._fd, size, 0)
            cut = data.rfind(b"\n") + 1
            self._good = 0 if data.count(b"\n") < 2 else cut
            self._rewrite(b"" if self._good else head)
        self._pending: bytes | None = None

    def _rewrite(self, data: bytes) -> None:
        """Cut the file at the last whole batch (when a write may have gone past it) and
        write ``data`` after it."""
        if self._cut:
            os.ftruncate(self._fd, self._good)
        self._cut = True
        view, written = memoryview(data), 0
        while written < len(data):
            written += os.pwrite(self._fd, view[written:], self._good + written)
        self._good += len(data)
        self._cut = False

    def append(self, rows: Iterable[SweepRow]) -> list[tuple[int, int, bytes]]:
        """Write ``rows``; returns each one's place: the byte offset and length of its CSV
        line in the journal (after its digest and comma), and its digest."""
        lines = [row.csv_line().encode() for row in rows]
        digests = [row_digest(line) for line in lines]
        placed, at = [], self._good
        for line, digest in zip(lines, digests):
            placed.append((at + DIGEST_HEX + 1, len(line), digest))
            at += DIGEST_HEX + 1 + len(line)
        self._pending = b"".join(digest.hex().encode() + b"," + line
                                 for line, digest in zip(lines, digests))
        self._rewrite(self._pending)
        self._pending = None
        return placed

    def close(self) -> None:
        if self._fd is None:
            return
        try:
            if self._pending is not None:  # a batch cut by an interrupt: write it whole
                self._rewrite(self._pending)
                self._pending = None
        finally:
            os.close(self._fd)
            self._fd = None

    def remove(self) -> None:
        self.close()
        self.path.unlink(missing_ok=True)
