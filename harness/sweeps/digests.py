"""The digests of a sweep's rows (:mod:`harness.sweeps.storage`): an 8-byte blake2b of each
row's canonical line (:meth:`SweepRow.csv_line`), kept by grid point in the CSV's provenance
(``row_digests``, hex) and before each row of the journal, so that ``--resume`` refuses a
row edited by hand (a changed value, ``converged`` flipped) or added, naming its line."""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ..errors import SweepError
from .rows import SweepRow

__all__ = ["DIGEST_SIZE", "DIGEST_HEX", "row_digest", "journal_line", "with_row_digests",
           "row_digests", "edited"]

#: Bytes of a row's digest (blake2b): a hand edit is caught but for a chance of 2**-64.
DIGEST_SIZE = 8
#: Hex digits of a digest (before each journal row, then a comma).
DIGEST_HEX = 2 * DIGEST_SIZE


def row_digest(line: bytes) -> bytes:
    """The digest of a row's canonical line (:meth:`SweepRow.csv_line`, with its newline)."""
    return hashlib.blake2b(line, digest_size=DIGEST_SIZE).digest()


def journal_line(row: SweepRow) -> str:
    """A row as the journal holds it: its hex digest, a comma, its CSV line."""
    line = row.csv_line()
    return row_digest(line.encode()).hex() + "," + line


def with_row_digests(record: dict, digests: np.ndarray) -> dict:
    """``record`` with the ``row_digests`` of a CSV (``digests``: one row of
    :data:`DIGEST_SIZE` bytes per grid point, zeros for a point without a row)."""
    return dict(record, row_digests=digests.tobytes().hex())


def row_digests(found: dict, points: int, source: Path) -> np.ndarray:
    """The ``row_digests`` of the provenance ``found`` (of the CSV ``source``, in
    ``source.provenance.json``) as an array ``(points, DIGEST_SIZE)``; SweepError if they
    are missing or damaged."""
    text = found.get("row_digests")
    try:
        if not isinstance(text, str) or len(text) != points * DIGEST_HEX:
            raise ValueError
        data = bytes.fromhex(text)
    except ValueError:
        raise SweepError(f"{source}.provenance.json: row_digests missing or damaged (not "
                         f"{points} digests), so --resume cannot check {source.name}; pass "
                         "--overwrite to recompute") from None
    return np.frombuffer(data, dtype=np.uint8).reshape(points, DIGEST_SIZE)


def edited(path: Path, number: int, row: SweepRow, expected: bytes | None) -> SweepError:
    """The error for line ``number`` of ``path`` whose row's digest is not ``expected``
    (None or zeros: the sweep wrote no row of that point)."""
    point = f"A = {row.A!r}, Omega = {row.forcing_frequency!r}"
    if expected is None or not any(expected):
        what = f"holds a row of {point} that the sweep did not write"
    else:
        what = f"({point}) is not the row the sweep wrote (edited or damaged)"
    return SweepError(f"{path} line {number} {what}; --resume refuses it: restore the file, "
                      "or pass --overwrite to recompute")
