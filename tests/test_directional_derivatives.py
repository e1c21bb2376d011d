"""fmi2GetDirectionalDerivative against central finite differences (relative
1e-6), for model exchange (derivatives, outputs and states with respect to
the states and tau, finite differences through fmi2SetContinuousStates /
fmi2SetReal) and for co-simulation at communication points (finite
differences from fresh initialisations at the perturbed states); and
fmi2GetRealOutputDerivatives against finite differences in time."""
from __future__ import annotations

import numpy as np
import pytest

from helpers.fmu_host import STATES, STATE_VRS, VR, make_host

KNOWNS = [VR["tau"]] + STATE_VRS
KNOWN_NAMES = ["tau"] + STATES
DERIVATIVES = list(range(8, 15))
OUTPUTS = STATE_VRS + [VR["kinetic_energy"], VR["constraint_force"]]
UNKNOWNS = DERIVATIVES + OUTPUTS
ODD = {"m": 1.7, "I": 0.8, "I_r": 0.3, "b": 0.6, "c": 0.9, "forcing_amplitude": 1.3,
       "forcing_frequency": 2.1, "forcing_phase": 0.4}
REL = 1e-6


def _close(dd, fd, what):
    err = np.abs(dd - fd) / np.maximum(1.0, np.abs(fd))
    assert np.all(err <= REL), (what, dd, fd, err)
    return float(np.max(err))


def _step(value):
    return 1e-6 * max(1.0, abs(value))


def _me_host(unzipped, md):
    host = make_host(unzipped, md, "ME", start=ODD)
    host.fmu.enterEventMode()
    host.fmu.newDiscreteStates()
    host.fmu.enterContinuousTimeMode()
    return host


def _me_set(host, t, x, tau):
    host.fmu.setTime(t)
    host.fmu.setContinuousStates(np.ctypeslib.as_ctypes(np.array(x, float)), 7)
    host.fmu.setReal([VR["tau"]], [tau])


def test_model_exchange_jacobian_matches_finite_differences(unzipped, model_description):
    host = _me_host(unzipped, model_description)
    rng = np.random.default_rng(11)
    worst = 0.0
    try:
        for _ in range(12):
            t, x, tau = rng.uniform(0, 30), rng.normal(scale=2.0, size=7), rng.normal()
            point = np.concatenate([[tau], x])
            jac = np.empty((len(UNKNOWNS), len(KNOWNS)))
            fd = np.empty_like(jac)
            for j, known in enumerate(KNOWNS):
                _me_set(host, t, x, tau)
                jac[:, j] = host.fmu.getDirectionalDerivative(UNKNOWNS, [known], [1.0])
                h = _step(point[j])
                values = []
                for sign in (1, -1):
                    p = point.copy()
                    p[j] += sign * h
                    _me_set(host, t, p[1:], p[0])
                    values.append(np.array(host.fmu.getReal(UNKNOWNS)))
                fd[:, j] = (values[0] - values[1]) / (2 * h)
            worst = max(worst, _close(jac, fd, "ME Jacobian"))
            # a combined seed is the same linear combination of the columns
            seed = rng.normal(size=len(KNOWNS))
            _me_set(host, t, x, tau)
            combined = np.array(host.fmu.getDirectionalDerivative(UNKNOWNS, KNOWNS, list(seed)))
            assert np.allclose(combined, jac @ seed, rtol=1e-13, atol=1e-13)
            # the directional derivative changes nothing
            assert host.fmu.getReal([VR["tau"]] + STATE_VRS) == list(point)
        assert host.errors() == []
    finally:
        host.free()
    print("ME directional derivatives vs FD, worst relative error:", worst)
    # not vacuous: the derivatives do depend on every known
    assert np.all(np.any(np.abs(fd) > 1e-3, axis=0))


def _cs_outputs(fresh, t, point):
    """Outputs of an instance initialised at time t with tau, states = point."""
    fresh.fmu.reset()
    fresh.fmu.setupExperiment(startTime=t)
    fresh.fmu.enterInitializationMode()
    fresh.fmu.setReal(list(ODD_VRS) + KNOWNS, list(ODD.values()) + list(point))
    fresh.fmu.exitInitializationMode()
    return np.array(fresh.fmu.getReal(UNKNOWNS))


ODD_VRS = [VR[k] for k in ODD]


def test_co_simulation_directional_derivatives_at_communication_points(unzipped, model_description):
    host = make_host(unzipped, model_description, start=ODD)
    fresh = make_host(unzipped, model_description, initialize=False)
    tau = 0.3
    host.fmu.setReal([VR["tau"]], [tau])
    worst = 0.0
    t = 0.0
    try:
        for stop in (0.7, 3.1, 8.4, 15.0):
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=stop - t)
            t = stop
            point = np.array(host.fmu.getReal(KNOWNS))
            # the fresh instance reproduces the outputs at the unperturbed point
            assert np.allclose(_cs_outputs(fresh, t, point), host.fmu.getReal(UNKNOWNS),
                               rtol=1e-15, atol=1e-15)
            jac = np.column_stack([host.fmu.getDirectionalDerivative(UNKNOWNS, [k], [1.0])
                                   for k in KNOWNS])
            fd = np.empty_like(jac)
            for j in range(len(KNOWNS)):
                h = _step(point[j])
                plus, minus = point.copy(), point.copy()
                plus[j] += h
                minus[j] -= h
                fd[:, j] = (_cs_outputs(fresh, t, plus) - _cs_outputs(fresh, t, minus)) / (2 * h)
            worst = max(worst, _close(jac, fd, f"CS Jacobian at t = {t}"))
        assert host.errors() == [] and fresh.errors() == []
    finally:
        host.free()
        fresh.free()
    print("CS directional derivatives vs FD, worst relative error:", worst)


@pytest.mark.parametrize("with_rate", [False, True])
def test_output_derivatives_match_finite_differences_in_time(unzipped, model_description, with_rate):
    """fmi2GetRealOutputDerivatives (order 1) of every output, with the
    built-in forcing and optionally a ramp on tau (so the input rate enters
    d(constraint_force)/dt), against (y(t+d) - y(t-d)) / 2d, d = 1e-4."""
    host = make_host(unzipped, model_description, start=ODD)
    delta = 1e-4
    worst = 0.0
    t = 0.0
    try:
        for stop in (1.0, 4.3, 9.9):
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=stop - delta - t)
            t = stop - delta
            host.fmu.setReal([VR["tau"]], [0.4])
            if with_rate:
                host.fmu.setRealInputDerivatives([VR["tau"]], [1], [-0.8])
            before = np.array(host.fmu.getReal(OUTPUTS))
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=delta)
            t = stop
            rate = np.array(host.fmu.getRealOutputDerivatives(OUTPUTS, [1] * len(OUTPUTS)))
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=delta)
            t = stop + delta
            after = np.array(host.fmu.getReal(OUTPUTS))
            fd = (after - before) / (2 * delta)
            err = np.abs(rate - fd) / np.maximum(1.0, np.abs(fd))
            assert np.all(err < REL), (stop, rate, fd, err)
            worst = max(worst, float(np.max(err)))
        assert host.errors() == []
    finally:
        host.free()
    print("output derivatives vs FD in time, worst relative error:", worst)
