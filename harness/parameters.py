"""Physical parameters of the dissipative Chaplygin sleigh with a balanced rotor.

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Section 2, equations (6)-(8).
All quantities are in SI units.

The fields have descriptive names (``mass``, ``inertia``, ...); the FMU's and the scenario
files' names ``m, I, I_r, b, c`` are accepted as keyword arguments and read as properties
(:data:`FMU_NAMES`).  The validation is the C model's (``fmu/src/plant/sleigh_parameters.h``):
``m`` and ``I_r`` finite and > 0, ``I``, ``b`` and ``c`` finite and >= 0.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from . import defaults
from .errors import InputError

__all__ = ["SleighParameters", "FMU_NAMES", "POSITIVE_FIELDS"]

#: The FMU's (and the scenario files') name of each field, in the fields' order.
FMU_NAMES = {"mass": "m", "inertia": "I", "rotor_inertia": "I_r", "wheel_offset": "b",
             "damping": "c"}
#: The fields the C model requires > 0 (rule POSITIVE); the others are >= 0 (NONNEGATIVE).
POSITIVE_FIELDS = ("mass", "rotor_inertia")

_UNSET = object()


@dataclass(frozen=True, init=False)
class SleighParameters:
    """Mass and geometry of the sleigh; defaults are the paper's values (alpha = 2.5).

    ``SleighParameters(m=1.0, I=1.0, I_r=0.5, b=1.0, c=0.5)`` and
    ``SleighParameters(mass=1.0, inertia=1.0, rotor_inertia=0.5, wheel_offset=1.0,
    damping=0.5)`` are the same (a field given under both names is refused).

    Attributes:
        mass: sleigh mass ``m`` [kg], > 0.
        inertia: sleigh moment of inertia about the centre of mass ``I`` [kg m^2], >= 0.
        rotor_inertia: inertia of the balanced rotor ``I_r`` [kg m^2], > 0.
        wheel_offset: distance ``b`` from the knife edge/wheel to the centre of mass [m], >= 0.
        damping: viscous coefficient ``c`` of the longitudinal dissipation [N s/m], >= 0.

    Raises:
        InputError: a value that is not a finite number or breaks its rule, or a field
            given twice.

    >>> SleighParameters(m=2.0, b=0.5) == SleighParameters(mass=2.0, wheel_offset=0.5)
    True
    >>> SleighParameters(I_r=0.25).I_r
    0.25
    """

    mass: float = defaults.MASS
    inertia: float = defaults.INERTIA
    rotor_inertia: float = defaults.ROTOR_INERTIA
    wheel_offset: float = defaults.WHEEL_OFFSET
    damping: float = defaults.DAMPING

    def __init__(self, mass=_UNSET, inertia=_UNSET, rotor_inertia=_UNSET, wheel_offset=_UNSET,
                 damping=_UNSET, *, m=_UNSET, I=_UNSET, I_r=_UNSET, b=_UNSET,  # noqa: E741
                 c=_UNSET) -> None:
        given = {"mass": mass, "inertia": inertia, "rotor_inertia": rotor_inertia,
                 "wheel_offset": wheel_offset, "damping": damping}
        short = {"m": m, "I": I, "I_r": I_r, "b": b, "c": c}
        for field_name, fmu_name in FMU_NAMES.items():
            value, alias = given[field_name], short[fmu_name]
            if alias is not _UNSET:
                if value is not _UNSET:
                    raise InputError(f"SleighParameters: give {fmu_name} or {field_name}, not "
                                     f"both (got {fmu_name}={alias!r}, {field_name}={value!r})")
                value = alias
            if value is _UNSET:
                value = type(self).__dataclass_fields__[field_name].default
            object.__setattr__(self, field_name, value)
        self.__post_init__()

    def __post_init__(self) -> None:
        for name, fmu_name in FMU_NAMES.items():
            value = getattr(self, name)
            if (
                not isinstance(value, numbers.Real)
                or isinstance(value, bool)
                or not math.isfinite(value)
            ):
                raise InputError(f"SleighParameters.{name} ({fmu_name}) must be a finite "
                                 f"number, got {value!r}")
            if name in POSITIVE_FIELDS and not value > 0.0:
                raise InputError(f"SleighParameters.{name} ({fmu_name}) must be > 0, got {value!r}")
            if name not in POSITIVE_FIELDS and value < 0.0:
                raise InputError(f"SleighParameters.{name} ({fmu_name}) must be >= 0, got {value!r}")

    # The FMU's names, read-only.
    @property
    def m(self) -> float:
        """``mass`` [kg]."""
        return self.mass

    @property
    def I(self) -> float:  # noqa: E743
        """``inertia`` [kg m^2]."""
        return self.inertia

    @property
    def I_r(self) -> float:
        """``rotor_inertia`` [kg m^2]."""
        return self.rotor_inertia

    @property
    def b(self) -> float:
        """``wheel_offset`` [m]."""
        return self.wheel_offset

    @property
    def c(self) -> float:
        """``damping`` [N s/m]."""
        return self.damping

    def fmu_values(self) -> dict[str, float]:
        """The parameters under the FMU's names: ``{"m": ..., "I": ..., "I_r": ..., "b": ...,
        "c": ...}``."""
        return {fmu_name: float(getattr(self, name)) for name, fmu_name in FMU_NAMES.items()}

    @property
    def alpha(self) -> float:
        """Effective rotational inertia ``alpha = I + I_r + m b^2`` [kg m^2] (paper, after (16e))."""
        return self.inertia + self.rotor_inertia + self.mass * self.wheel_offset**2
