"""SleighParameters under the FMU's names (m, I, I_r, b, c) and the C model's rules: the
same values are accepted or refused by SleighParameters and by both plant FMUs."""
from __future__ import annotations

import math
from dataclasses import asdict, replace

import pytest

from harness import SleighParameters
from harness.errors import InputError
from harness.fmu.plant import open_plant
from helpers.parameter_probe import OK, probe

from helpers.paths import FMU3_PATH, FMU_PATH

NAMES = {"mass": "m", "inertia": "I", "rotor_inertia": "I_r", "wheel_offset": "b",
         "damping": "c"}


def test_the_fmu_names_are_keyword_arguments_and_properties():
    long = SleighParameters(mass=1.7, inertia=0.8, rotor_inertia=0.3, wheel_offset=0.6,
                            damping=0.9)
    short = SleighParameters(m=1.7, I=0.8, I_r=0.3, b=0.6, c=0.9)
    assert short == long and SleighParameters(1.7, 0.8, 0.3, 0.6, 0.9) == long
    assert (short.m, short.I, short.I_r, short.b, short.c) == (1.7, 0.8, 0.3, 0.6, 0.9)
    assert short.fmu_values() == {"m": 1.7, "I": 0.8, "I_r": 0.3, "b": 0.6, "c": 0.9}
    assert replace(short, damping=0.1).c == 0.1 and asdict(short)["wheel_offset"] == 0.6
    assert short.alpha == pytest.approx(0.8 + 0.3 + 1.7 * 0.6 ** 2, rel=1e-15)
    assert SleighParameters(b=0.25) == SleighParameters(wheel_offset=0.25)   # others default
    with pytest.raises(InputError, match="give b or wheel_offset, not both"):
        SleighParameters(b=0.5, wheel_offset=0.5)
    with pytest.raises(TypeError):
        SleighParameters(alpha=2.0)


def test_the_fmu_runs_with_the_parameters_given_under_its_names():
    """d der(omega) / d tau = 1 / alpha (paper (7)), alpha = I + I_r + m b^2 of the values
    given as m, I, I_r, b (not the defaults' 2.5)."""
    params = SleighParameters(m=1.7, I=0.8, I_r=0.3, b=0.6, c=0.9)
    with open_plant(FMU_PATH, parameters=params) as plant:
        plant.reset(initial_state=(0.3, -0.2))
        (value,) = plant.directional_derivatives(["der(omega)"], ["tau"], [1.0])
    assert value == pytest.approx(1.0 / (0.8 + 0.3 + 1.7 * 0.36), rel=1e-14)


# Values around each rule's edge, every one fed to SleighParameters and to the FMUs.
CANDIDATES = [0.0, -0.0, 5e-324, -5e-324, 1e-300, 0.5, -0.5, 1e300, math.inf, -math.inf,
              math.nan]


def _python_accepts(field: str, value: float) -> bool:
    try:
        SleighParameters(**{field: value})
    except InputError:
        return False
    return True


@pytest.mark.parametrize("fmu", [FMU_PATH, FMU3_PATH], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("field", list(NAMES))
def test_python_and_the_fmu_accept_and_refuse_the_same_values(fmu, field):
    name = NAMES[field]
    disagreements = []
    for value in CANDIDATES:
        fmu_accepts = probe(fmu, name, value).status == OK
        if fmu_accepts != _python_accepts(field, value):
            disagreements.append((value, fmu_accepts))
    assert disagreements == [], f"{name}: (value, FMU accepts) where Python differs"
    # the rules themselves, so that agreement is not agreement on accepting everything
    assert _python_accepts(field, 0.5) and not _python_accepts(field, -0.5)
    assert not _python_accepts(field, math.nan) and not _python_accepts(field, math.inf)
    assert _python_accepts(field, 0.0) == (name in ("I", "b", "c"))
