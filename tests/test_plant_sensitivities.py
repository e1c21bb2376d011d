"""The plant FMU's sensitivities: with the parameter ``sensitivities`` = 1 it integrates the
variational equations of (u, omega) alongside its state, and its outputs du_du0, du_domega0,
domega_du0, domega_domega0 are d(u, omega)(t) / d(u, omega)(t_0), t_0 the end of
initialisation; over one forcing period, the monodromy matrix of the period map.

Checked against an independent truth: the equations (6)-(7) and their Jacobian written out
again here and integrated by scipy's DOP853 at tight tolerances, and central differences of
that same scipy flow.  The base trajectory is bit for bit the same with the sensitivities on
or off (the step-size control sees the base state only), in both FMI versions; the serialised
FMU state carries them.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from helpers.fmi3_host import make_host3
from helpers.fmu_host import STATE_VRS, VR, make_host
from helpers.reference_model import ALPHA, B, C, M

SENSITIVITIES = ["du_du0", "du_domega0", "domega_du0", "domega_domega0"]
SENSITIVITY_VRS = [VR[n] for n in SENSITIVITIES]
AMPLITUDE, FREQUENCY = 6.0, 1.3
PERIOD = 2.0 * math.pi / FREQUENCY
START = {"u": 0.45, "omega": -0.3, "forcing_amplitude": AMPLITUDE,
         "forcing_frequency": FREQUENCY}


def _reduced(t, s):
    u, w = s[0], s[1]
    return [B * w * w - (C / M) * u,
            (-M * B * u * w + AMPLITUDE * math.sin(FREQUENCY * t)) / ALPHA]


def _variational(t, s):
    """(u, w) and Phi row-major: Phi' = J Phi, J the Jacobian of (6)-(7) written out here."""
    u, w = s[0], s[1]
    j = np.array([[-C / M, 2.0 * B * w], [-M * B * w / ALPHA, -M * B * u / ALPHA]])
    phi = np.asarray(s[2:]).reshape(2, 2)
    return list(_reduced(t, s)) + list((j @ phi).ravel())


def _scipy_flow(rhs, y0, t_end):
    sol = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-13, atol=1e-15)
    assert sol.success, sol.message
    return sol.y[:, -1]


def _reference_monodromy(t_end: float) -> tuple[np.ndarray, np.ndarray]:
    """Phi(t_end) from the variational equations and from central differences of the flow."""
    u0, w0 = START["u"], START["omega"]
    phi = _scipy_flow(_variational, [u0, w0, 1.0, 0.0, 0.0, 1.0], t_end)[2:]
    h = 1e-5
    columns = []
    for du, dw in ((h, 0.0), (0.0, h)):
        plus = _scipy_flow(_reduced, [u0 + du, w0 + dw], t_end)
        minus = _scipy_flow(_reduced, [u0 - du, w0 - dw], t_end)
        columns.append((plus - minus) / (2.0 * h))
    return phi, np.array(columns).T.ravel()


def _steps(host, get, free, steps: int, t_end: float):
    """(states, sensitivities) after each of ``steps`` equal doSteps to ``t_end``, read with
    ``get`` (getReal or getFloat64); the instance is freed by ``free``."""
    try:
        states, sensitivities = [], []
        t, h = 0.0, t_end / steps
        for k in range(steps):
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t = (k + 1) * h
            states.append(get(host.fmu)(STATE_VRS))
            sensitivities.append(get(host.fmu)(SENSITIVITY_VRS))
        return np.array(states), np.array(sensitivities)
    finally:
        free(host)


def _run2(unzipped, model_description, on: float, steps: int, t_end: float):
    host = make_host(unzipped, model_description, start={**START, "sensitivities": on})
    return _steps(host, lambda fmu: fmu.getReal, lambda h: h.free(), steps, t_end)


def _run3(unzipped3, md3, on: float, steps: int, t_end: float):
    host = make_host3(unzipped3, md3, start={**START, "sensitivities": on})
    return _steps(host, lambda fmu: fmu.getFloat64, lambda h: h.fmu.freeInstance(), steps, t_end)


@pytest.mark.parametrize("steps", [1, 16])
def test_the_sensitivities_over_a_period_are_the_monodromy_of_an_independent_integration(
        unzipped, model_description, steps):
    _, fmu = _run2(unzipped, model_description, 1.0, steps, PERIOD)
    variational, differences = _reference_monodromy(PERIOD)
    assert np.max(np.abs(variational - differences)) < 1e-9  # the two references agree (2.1e-10)
    scale = np.max(np.abs(variational))
    # The FMU's rel_tol is 1e-10 on its state; the sensitivities ride on the same steps.
    assert np.max(np.abs(fmu[-1] - variational)) <= 2e-9 * scale, (fmu[-1], variational)  # 2.9e-10


def test_the_base_trajectory_is_bit_identical_with_the_sensitivities_on_or_off(
        unzipped, model_description, unzipped3, md3):
    off, identity = _run2(unzipped, model_description, 0.0, 40, 3.0 * PERIOD)
    on, integrated = _run2(unzipped, model_description, 1.0, 40, 3.0 * PERIOD)
    assert np.array_equal(off, on)
    assert np.array_equal(identity, np.tile([1.0, 0.0, 0.0, 1.0], (40, 1)))
    assert not np.array_equal(integrated, identity)
    off3, identity3 = _run3(unzipped3, md3, 0.0, 40, 3.0 * PERIOD)
    on3, integrated3 = _run3(unzipped3, md3, 1.0, 40, 3.0 * PERIOD)
    assert np.array_equal(off3, on3) and np.array_equal(on3, on)
    assert np.array_equal(identity3, identity) and np.array_equal(integrated3, integrated)


def test_the_sensitivities_restart_at_each_initialisation(unzipped, model_description):
    host = make_host(unzipped, model_description, start={**START, "sensitivities": 1.0})
    try:
        host.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=PERIOD)
        first = host.fmu.getReal(SENSITIVITY_VRS)
        host.fmu.reset()
        host.fmu.setupExperiment(startTime=0.0)
        host.fmu.enterInitializationMode()
        host.fmu.setReal([VR[k] for k in START] + [VR["sensitivities"]],
                         list(START.values()) + [1.0])
        assert host.fmu.getReal(SENSITIVITY_VRS) == [1.0, 0.0, 0.0, 1.0]
        host.fmu.exitInitializationMode()
        assert host.fmu.getReal(SENSITIVITY_VRS) == [1.0, 0.0, 0.0, 1.0]
        host.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=PERIOD)
        assert host.fmu.getReal(SENSITIVITY_VRS) == first
    finally:
        host.free()


def test_a_serialised_state_carries_the_sensitivities(unzipped, model_description):
    start = {**START, "sensitivities": 1.0}
    host = make_host(unzipped, model_description, start=start)
    other = make_host(unzipped, model_description, start={"sensitivities": 0.0})
    try:
        host.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5 * PERIOD)
        blob = host.fmu.serializeFMUstate(host.fmu.getFMUstate())
        host.fmu.doStep(currentCommunicationPoint=0.5 * PERIOD, communicationStepSize=0.5 * PERIOD)
        expected = host.fmu.getReal(SENSITIVITY_VRS + STATE_VRS)
        other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(blob))
        assert other.fmu.getReal([VR["sensitivities"]]) == [1.0]
        other.fmu.doStep(currentCommunicationPoint=0.5 * PERIOD, communicationStepSize=0.5 * PERIOD)
        assert other.fmu.getReal(SENSITIVITY_VRS + STATE_VRS) == expected
    finally:
        host.free()
        other.free()
