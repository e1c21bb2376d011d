"""The sweep CSV: one :class:`SweepRow` per grid point, floats written with ``repr`` (exact
round trip), columns :data:`CSV_COLUMNS`."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..analysis.limit_cycle import LimitCycle
from ..errors import SweepError

__all__ = ["CSV_COLUMNS", "CSV_HEADER", "SweepRow", "read_rows"]

#: Columns of sweep.csv, in order (``omega`` is the forcing frequency Omega, rad/s).
CSV_COLUMNS = ("A", "omega", "u0", "vnet", "C_u", "C_w", "periods", "max_multiplier", "converged")
CSV_HEADER = ",".join(CSV_COLUMNS) + "\n"


@dataclass(frozen=True)
class SweepRow:
    """One grid point: the measures of its limit cycle (NaN where ``converged`` is False).

    ``vnet`` is the signed net speed [m/s]; ``periods`` the forcing periods integrated;
    ``max_multiplier`` the largest Floquet multiplier modulus.
    """

    A: float
    forcing_frequency: float
    u0: float
    vnet: float
    C_u: float
    C_w: float
    periods: int
    max_multiplier: float
    converged: bool

    @classmethod
    def from_cycle(cls, cycle: LimitCycle) -> "SweepRow":
        return cls(A=float(cycle.amplitude), forcing_frequency=float(cycle.forcing_frequency), u0=float(cycle.u0),
                   vnet=float(cycle.vnet_signed), C_u=float(cycle.C_u), C_w=float(cycle.C_w),
                   periods=int(cycle.periods), max_multiplier=float(cycle.max_multiplier),
                   converged=bool(cycle.converged))

    @property
    def key(self) -> tuple[float, float]:
        return (self.A, self.forcing_frequency)

    def csv_line(self) -> str:
        # repr: the shortest text that reads back as the same float (one f-string: the
        # sweep's parent formats every row it journals)
        return (f"{float(self.A)!r},{float(self.forcing_frequency)!r},{float(self.u0)!r},"
                f"{float(self.vnet)!r},{float(self.C_u)!r},{float(self.C_w)!r},"
                f"{int(self.periods)},{float(self.max_multiplier)!r},"
                f"{'true' if self.converged else 'false'}\n")

    @classmethod
    def parse(cls, line: str) -> "SweepRow | None":
        """The row of a complete CSV line, or None if the line is malformed or truncated."""
        if not line.endswith("\n"):
            return None
        fields = line.rstrip("\n").split(",")
        if len(fields) != len(CSV_COLUMNS) or fields[-1] not in ("true", "false"):
            return None
        try:
            values = [float(f) for f in fields[:6]]
            periods = int(fields[6])
            largest = float(fields[7])
        except ValueError:
            return None
        return cls(*values, periods=periods, max_multiplier=largest,
                   converged=fields[-1] == "true")


def read_rows(csv_path: str | Path) -> list[SweepRow]:
    """The complete, well-formed rows of a sweep CSV (a truncated last line is dropped).

    Raises SweepError if the file's header is not :data:`CSV_HEADER`.
    """
    try:
        text = Path(csv_path).read_text()
    except UnicodeDecodeError:
        raise SweepError(f"{csv_path} is not a sweep CSV (not text)") from None
    if not text:
        return []
    lines = text.splitlines(keepends=True)
    if lines[0] != CSV_HEADER:
        if not CSV_HEADER.startswith(lines[0]) or len(lines) > 1:
            raise SweepError(f"{csv_path} is not a sweep CSV (header {lines[0].strip()!r})")
        return []
    rows = []
    for line in lines[1:]:
        row = SweepRow.parse(line)
        if row is not None:
            rows.append(row)
    return rows
