"""Co-simulation accuracy against the independent scipy reference, and the
order of accuracy of the input interpolation (zero-order hold, order 1, 2)."""
from __future__ import annotations

import numpy as np
import pytest

from helpers.fmu_host import STATES, make_host, run_cs
from helpers.reference_model import reference, sine


def _builtin_run(unzipped, md, step, stop=50.0):
    host = make_host(unzipped, md, start={"forcing_amplitude": 2.0, "forcing_frequency": 1.0})
    try:
        return run_cs(host, stop, step)
    finally:
        host.free()


@pytest.mark.parametrize("step", [0.1, 1.0])
def test_builtin_forcing_matches_reference(unzipped, model_description, step):
    times, states = _builtin_run(unzipped, model_description, step)
    expected = reference(times, sine(2.0, 1.0))
    errors = np.max(np.abs(states - expected), axis=0)
    print(dict(zip(STATES, errors)))
    assert np.all(errors < 1e-7), dict(zip(STATES, errors))


def test_result_does_not_depend_on_the_communication_step(unzipped, model_description):
    """Same final state at steps 1.0, 0.1 and an irregular sequence."""
    _, coarse = _builtin_run(unzipped, model_description, 1.0, stop=20.0)
    _, fine = _builtin_run(unzipped, model_description, 0.1, stop=20.0)
    host = make_host(unzipped, model_description, start={"forcing_amplitude": 2.0})
    rng = np.random.default_rng(1)
    t = 0.0
    try:
        while t < 20.0:
            h = min(float(rng.uniform(0.001, 0.7)), 20.0 - t)
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
        irregular = host.states()
    finally:
        host.free()
    assert np.max(np.abs(coarse[-1] - fine[-1])) < 1e-8
    assert np.max(np.abs(irregular - fine[-1])) < 1e-8


def taylor(t: float):
    """tau = 2 sin t with its exact first and second derivatives at t."""
    return 2.0 * np.sin(t), 2.0 * np.cos(t), -2.0 * np.sin(t)


def interpolating(step: float):
    """Derivatives of the quadratic through tau at t, t + h/2, t + h: its
    error integrates to O(h^5) per step instead of the Taylor O(h^4)."""
    def tau(t: float):
        f0, f1, f2 = (2.0 * np.sin(t + s) for s in (0.0, step / 2, step))
        return f0, (-3.0 * f0 + 4.0 * f1 - f2) / step, 4.0 * (f0 - 2.0 * f1 + f2) / step**2
    return tau


def _external_run(unzipped, md, step, order, stop=50.0, tau=taylor, truth=None):
    host = make_host(unzipped, md)
    try:
        times, states = run_cs(host, stop, step, tau=tau, derivative_order=order)
    finally:
        host.free()
    expected = reference(times, truth or sine(2.0, 1.0))
    return np.max(np.abs(states - expected), axis=0)


def test_external_torque_with_second_order_derivatives(unzipped, model_description):
    errors = _external_run(unzipped, model_description, 0.05, order=2, tau=interpolating(0.05))
    print(dict(zip(STATES, errors)))
    assert np.all(errors < 1e-6), dict(zip(STATES, errors))


def test_input_polynomial_is_integrated_exactly(unzipped, model_description):
    """Against a reference driven by the very same piecewise quadratic
    (integrated piece by piece, restarting at every communication point), the
    only error left is the FMU's integrator: far below the input's own."""
    step, stop = 0.05, 10.0
    host = make_host(unzipped, model_description)
    try:
        times, states = run_cs(host, stop, step, tau=taylor, derivative_order=2)
    finally:
        host.free()
    expected = [np.zeros(7)]
    for t0, t1 in zip(times[:-1], times[1:]):
        value, d1, d2 = taylor(t0)
        piece = lambda t, t0=t0, v=value, d1=d1, d2=d2: v + d1 * (t - t0) + 0.5 * d2 * (t - t0) ** 2
        expected.append(reference(np.array([t0, t1]), piece, state0=expected[-1])[-1])
    errors = np.max(np.abs(states - np.array(expected)), axis=0)
    assert np.all(errors < 1e-9), dict(zip(STATES, errors))


@pytest.mark.parametrize("order", [0, 1, 2])
def test_input_interpolation_has_its_order(unzipped, model_description, order):
    """Halving the step divides the error by 2^(order+1): a Taylor
    polynomial of degree p over each step leaves an O(h^(p+1)) error."""
    coarse = _external_run(unzipped, model_description, 0.1, order, stop=20.0)
    fine = _external_run(unzipped, model_description, 0.05, order, stop=20.0)
    observed = np.log2(np.max(coarse[:3]) / np.max(fine[:3]))  # u, omega, theta
    print(order, coarse[:3], fine[:3], observed)
    assert abs(observed - (order + 1)) < 0.25, observed


def test_integrator_statistics_are_logged_at_terminate(unzipped, model_description):
    """logStatistics reports the work done; the count is consistent with
    Dormand-Prince's cost: one fresh k1 at the first doStep (each later one takes the
    previous step's last stage: first same as last, the time, state and input unchanged
    between doSteps), six stages per attempted step, plus one evaluation for the first
    step-size estimate."""
    import re

    host = make_host(unzipped, model_description, start={"forcing_amplitude": 2.0})
    try:
        host.fmu.setDebugLogging(True, ["logStatistics"])
        run_cs(host, 10.0, 0.5)
        host.fmu.terminate()
        messages = [r.message for r in host.log if r.category == "logStatistics"]
    finally:
        host.free()
    assert len(messages) == 1, host.log
    rhs, accepted, rejected = map(int, re.findall(
        r"(\d+) right-hand-side evaluations, (\d+) accepted and (\d+) rejected", messages[0])[0])
    assert accepted >= 20
    assert rhs == 1 + 6 * (accepted + rejected) + 1
