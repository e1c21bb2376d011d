"""Model exchange: fmpy's CVode driving the FMU against the independent scipy
DOP853 reference, the right-hand side and outputs at arbitrary points against
the paper's equations typed in here, and the ME call sequence."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp

from helpers import reference_model
from helpers.fmu_host import STATES, VR, initialize_with, make_host
from helpers.reference_model import reference, sine

NX = len(STATES)


def test_cvode_matches_reference(fmu_path):
    """simulate_fmu(ModelExchange) with CVode (BDF, rtol 1e-10, atol 1e-10 x
    nominal 1): every state within 1e-5 of DOP853 at rtol 1e-12 (measured:
    ~3e-7 worst, on phi)."""
    result = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", solver="CVode",
                          relative_tolerance=1e-10, stop_time=50.0, output_interval=0.1,
                          start_values={"forcing_amplitude": 2.0}, output=STATES)
    stop_time = 50.0
    times = result["time"]
    assert times[0] == 0.0 and times[-1] == pytest.approx(stop_time)
    assert len(times) == int(round(stop_time / 0.1)) + 1
    states = np.column_stack([result[s] for s in STATES])
    expected = reference(times, sine(2.0, 1.0))
    errors = np.max(np.abs(states - expected), axis=0)
    print("ME (CVode) vs reference:", {k: float(v) for k, v in zip(STATES, errors)})
    assert np.all(errors < 1e-5), dict(zip(STATES, errors))
    # the trajectory is not trivial: the sleigh moves and turns
    assert np.ptp(states[:, STATES.index("x")]) > 1.0 and np.ptp(states[:, STATES.index("theta")]) > 1.0


def _continuous_time_host(unzipped, md, start=None):
    host = make_host(unzipped, md, "ME", start=start)
    host.fmu.enterEventMode()
    flags = host.fmu.newDiscreteStates()
    assert flags == (False, False, False, False, False, 0.0)
    host.fmu.enterContinuousTimeMode()
    return host


def _set(host, t, x):
    host.fmu.setTime(t)
    host.fmu.setContinuousStates((np.ctypeslib.as_ctypes(np.ascontiguousarray(x, float))), NX)


def _derivatives(host):
    dx = np.zeros(NX)
    host.fmu.getDerivatives(np.ctypeslib.as_ctypes(dx), NX)
    return dx


def test_scipy_driving_the_me_interface_matches_reference(unzipped, model_description):
    """DOP853 integrating fmi2SetTime/SetContinuousStates/GetDerivatives gives
    the reference trajectory (the same integrator on the same equations:
    agreement to ~1e-9 means the FMU's right-hand side is the paper's)."""
    host = _continuous_time_host(unzipped, model_description, {"forcing_amplitude": 2.0})
    try:
        def rhs(t, x):
            _set(host, t, x)
            return _derivatives(host)

        times = np.linspace(0.0, 30.0, 301)
        sol = solve_ivp(rhs, (0.0, 30.0), np.zeros(NX), method="DOP853", rtol=1e-12,
                        atol=1e-14, t_eval=times)
        assert sol.success
        assert host.errors() == []
    finally:
        host.free()
    errors = np.max(np.abs(sol.y.T - reference(times, sine(2.0, 1.0))), axis=0)
    print("scipy through the ME interface vs reference:", errors)
    assert np.all(errors < 1e-9)


def paper_rhs(p, t, s, tau):
    """(4)-(8) with tau_total = tau + A sin(Omega t + phase), typed in again."""
    u, w, th, _x, _y, _phi, phi_dot = s
    m, inertia, i_r, b, c = p["m"], p["I"], p["I_r"], p["b"], p["c"]
    total = tau + p["forcing_amplitude"] * np.sin(p["forcing_frequency"] * t + p["forcing_phase"])
    alpha = inertia + i_r + m * b * b
    return np.array([b * w * w - c / m * u, (-m * b * u * w + total) / alpha, w,
                     u * np.cos(th) - w * b * np.sin(th), u * np.sin(th) + w * b * np.cos(th),
                     phi_dot, -total / i_r]), total


ODD = {"m": 1.7, "I": 0.8, "I_r": 0.3, "b": 0.6, "c": 0.9, "forcing_amplitude": 1.3,
       "forcing_frequency": 2.1, "forcing_phase": 0.4}


def test_derivatives_and_outputs_at_random_points(unzipped, model_description):
    """fmi2GetDerivatives, getReal of der(*), kinetic_energy and
    constraint_force at random (t, x, tau), non-paper parameters, against the
    equations typed in here: to rounding."""
    host = _continuous_time_host(unzipped, model_description, ODD)
    rng = np.random.default_rng(7)
    p = ODD
    try:
        for _ in range(50):
            t = rng.uniform(-10, 100)
            x = rng.normal(scale=3.0, size=NX)
            tau = rng.normal()
            _set(host, t, x)
            host.fmu.setReal([VR["tau"]], [tau])
            expected, total = paper_rhs(p, t, x, tau)
            got = _derivatives(host)
            scale = np.maximum(1.0, np.abs(expected))
            assert np.all(np.abs(got - expected) <= 1e-13 * scale), (got, expected)
            by_vr = np.array(host.fmu.getReal([VR[f"der({s})"] for s in STATES]))
            assert np.array_equal(by_vr, got)
            u, w, phi_dot = x[0], x[1], x[6]
            ke = (0.5 * p["m"] * (u * u + p["b"] ** 2 * w * w) + 0.5 * p["I"] * w * w
                  + 0.5 * p["I_r"] * (w + phi_dot) ** 2)
            force = p["m"] * (u * w + p["b"] * expected[1])
            ke_fmu, force_fmu = host.get("kinetic_energy", "constraint_force")
            assert ke_fmu == pytest.approx(ke, rel=1e-13)
            assert force_fmu == pytest.approx(force, rel=1e-12, abs=1e-12)
            assert np.array_equal(host.states(), x)
    finally:
        host.free()


def test_me_call_sequence(unzipped, model_description):
    """States in, states out; nominals 1; no event indicators; the integrator
    step completes without an event; terminate; a second run after reset is
    bit-identical to the first."""
    host = _continuous_time_host(unzipped, model_description, {"forcing_amplitude": 2.0})
    try:
        nominals = np.zeros(NX)
        host.fmu.getNominalsOfContinuousStates(np.ctypeslib.as_ctypes(nominals), NX)
        assert np.all(nominals == 1.0)
        host.fmu.getEventIndicators(None, 0)

        def euler_run():
            x = np.zeros(NX)
            for k in range(100):
                t = 0.01 * k
                _set(host, t, x)
                x = x + 0.01 * _derivatives(host)
                assert host.fmu.completedIntegratorStep() == (False, False)
            out = np.zeros(NX)
            _set(host, 1.0, x)
            host.fmu.getContinuousStates(np.ctypeslib.as_ctypes(out), NX)
            assert np.array_equal(out, x)
            return x

        first = euler_run()
        # Explicit Euler of the reference rhs, step by step: same arithmetic order
        # is not guaranteed, so compare to rounding.
        x = np.zeros(NX)
        for k in range(100):
            x = x + 0.01 * np.array(reference_model.rhs(0.01 * k, x, sine(2.0, 1.0)))
        assert np.max(np.abs(first - x)) < 1e-13
        host.fmu.terminate()
        initialize_with(host, {"forcing_amplitude": 2.0}, reset=True)
        host.fmu.enterEventMode()
        host.fmu.newDiscreteStates()
        host.fmu.enterContinuousTimeMode()
        assert np.array_equal(euler_run(), first)
        assert host.errors() == []
    finally:
        host.free()
