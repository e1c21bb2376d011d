"""Sweep grids: the ``LO:HI:N`` / comma-list SPEC syntax and the ``A x Omega`` grid."""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import defaults, validation
from ..errors import SweepError

__all__ = ["parse_spec", "SweepGrid", "GridPoints"]


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise SweepError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise SweepError(f"{what}: {text!r} is not finite")
    return value


def parse_spec(text: str, name: str = "SPEC") -> tuple[float, ...]:
    """Values of a SPEC: ``LO:HI:N`` (``N`` evenly spaced values, ends included) or a comma list.

    Raises SweepError naming the bad SPEC (empty, malformed, non-finite, ``N < 1``,
    ``LO > HI`` or duplicate values).
    """
    spec = str(text).strip()
    what = f"{name} {text!r}"
    if not spec:
        raise SweepError(f"{what}: empty; give LO:HI:N or a comma list")
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise SweepError(f"{what}: expected LO:HI:N")
        lo, hi = _number(parts[0], what), _number(parts[1], what)
        try:
            count = int(parts[2])
        except ValueError:
            raise SweepError(f"{what}: N = {parts[2]!r} is not an integer") from None
        if count < 1:
            raise SweepError(f"{what}: N = {count} must be >= 1")
        if count > defaults.MAX_SPEC_VALUES:
            raise SweepError(f"{what}: N = {count} is more than the cap {defaults.MAX_SPEC_VALUES}")
        if lo > hi:
            raise SweepError(f"{what}: LO = {lo!r} is above HI = {hi!r}")
        if count > 1 and lo == hi:
            raise SweepError(f"{what}: LO = HI gives {count} equal values")
        values = tuple(float(v) for v in np.linspace(lo, hi, count))
    else:
        if spec.count(",") >= defaults.MAX_SPEC_VALUES:
            raise SweepError(f"{what}: more than the cap {defaults.MAX_SPEC_VALUES} values")
        values = tuple(_number(part, what) for part in spec.split(","))
    if len(set(values)) != len(values):
        raise SweepError(f"{what}: duplicate values")
    return values


@dataclass(frozen=True)
class SweepGrid:
    """The product grid ``amplitudes x omegas``, amplitude-major.

    Attributes:
        amplitudes: ``A`` values [N m]; omegas: ``Omega`` values [rad/s], all > 0.
    """

    amplitudes: tuple[float, ...]
    omegas: tuple[float, ...]

    def __post_init__(self) -> None:
        amplitudes = tuple(validation.finite(a, "amplitude", SweepError) for a in self.amplitudes)
        omegas = tuple(validation.positive(w, "omega", SweepError, " rad/s") for w in self.omegas)
        if not amplitudes or not omegas:
            raise SweepError("the grid needs at least one amplitude and one omega")
        if len(set(amplitudes)) != len(amplitudes) or len(set(omegas)) != len(omegas):
            raise SweepError("the grid has duplicate values")
        size = len(amplitudes) * len(omegas)
        if size > defaults.MAX_GRID_POINTS:
            raise SweepError(f"the grid has {len(amplitudes)} x {len(omegas)} = {size} points, more "
                             f"than the cap {defaults.MAX_GRID_POINTS}")
        object.__setattr__(self, "amplitudes", amplitudes)
        object.__setattr__(self, "omegas", omegas)
        object.__setattr__(self, "_amplitude_index", {a: i for i, a in enumerate(amplitudes)})
        object.__setattr__(self, "_omega_index", {w: j for j, w in enumerate(omegas)})

    @classmethod
    def from_specs(cls, amplitude_spec: str, omega_spec: str) -> "SweepGrid":
        return cls(parse_spec(amplitude_spec, "amplitude SPEC"), parse_spec(omega_spec, "omega SPEC"))

    @property
    def points(self) -> tuple[tuple[float, float], ...]:
        """``(A, Omega)`` in grid order (amplitude-major)."""
        return tuple((a, w) for a in self.amplitudes for w in self.omegas)

    @property
    def size(self) -> int:
        return len(self.amplitudes) * len(self.omegas)

    def point(self, index: int) -> tuple[float, float]:
        """The ``(A, Omega)`` of grid index ``index`` (amplitude-major)."""
        i, j = divmod(int(index), len(self.omegas))
        return (self.amplitudes[i], self.omegas[j])

    def index(self, key: tuple[float, float]) -> int | None:
        """The grid index of ``(A, Omega)``, or None if it is not a point of the grid."""
        i = self._amplitude_index.get(key[0])  # type: ignore[attr-defined]
        j = self._omega_index.get(key[1])  # type: ignore[attr-defined]
        return None if i is None or j is None else i * len(self.omegas) + j

    def subset(self, indices: Sequence[int]) -> "GridPoints":
        """The points of ``indices`` as a sequence made on demand (no list of them held)."""
        return GridPoints(self, indices)


class GridPoints(Sequence):
    """Points of a grid by index: ``len``, indexing and slicing make ``(A, Omega)`` on demand."""

    def __init__(self, grid: SweepGrid, indices: Sequence[int]) -> None:
        self._grid, self._indices = grid, indices

    def __len__(self) -> int:
        return len(self._indices)

    def __getitem__(self, item):
        if isinstance(item, slice):
            return tuple(self._grid.point(i) for i in self._indices[item])
        return self._grid.point(self._indices[item])
