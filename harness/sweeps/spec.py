"""Sweep grids: the ``LO:HI:N`` / comma-list SPEC syntax and the ``A x Omega`` grid."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import defaults, validation
from ..errors import SweepError

__all__ = ["parse_spec", "SweepGrid"]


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
