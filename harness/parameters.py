"""Physical parameters of the dissipative Chaplygin sleigh with a balanced rotor.

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Section 2, equations (6)-(8).
All quantities are in SI units.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from . import defaults
from .errors import InputError

__all__ = ["SleighParameters"]


@dataclass(frozen=True)
class SleighParameters:
    """Mass and geometry of the sleigh; defaults are the paper's values (alpha = 2.5).

    Attributes:
        mass: sleigh mass ``m`` [kg].
        inertia: sleigh moment of inertia about the centre of mass ``I`` [kg m^2].
        rotor_inertia: inertia of the balanced rotor ``I_r`` [kg m^2].
        wheel_offset: distance ``b`` from the knife edge/wheel to the centre of mass [m].
        damping: viscous coefficient ``c`` of the longitudinal dissipation [N s/m].
    """

    mass: float = defaults.MASS
    inertia: float = defaults.INERTIA
    rotor_inertia: float = defaults.ROTOR_INERTIA
    wheel_offset: float = defaults.WHEEL_OFFSET
    damping: float = defaults.DAMPING

    def __post_init__(self) -> None:
        for name in ("mass", "inertia", "rotor_inertia", "wheel_offset", "damping"):
            value = getattr(self, name)
            if (
                not isinstance(value, numbers.Real)
                or isinstance(value, bool)
                or not math.isfinite(value)
            ):
                raise InputError(f"SleighParameters.{name} must be a finite number, got {value!r}")
        if self.mass <= 0.0:
            raise InputError(f"SleighParameters.mass must be > 0, got {self.mass!r}")
        for name in ("inertia", "rotor_inertia", "damping"):
            if getattr(self, name) < 0.0:
                raise InputError(f"SleighParameters.{name} must be >= 0, got {getattr(self, name)!r}")

    @property
    def alpha(self) -> float:
        """Effective rotational inertia ``alpha = I + I_r + m b^2`` [kg m^2] (paper, after (16e))."""
        return self.inertia + self.rotor_inertia + self.mass * self.wheel_offset**2
