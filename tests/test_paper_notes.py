"""The computations behind docs/paper-notes.md: where the paper's printed equations differ from
what its own numbers need.  Independent of the harness except where the FMU is the point
(scipy DOP853 on the paper's (4)-(8) in helpers.reference_model / helpers.shooting)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from harness.fmu.plant import open_plant

from helpers.reference_model import ALPHA, B, C, I_ROTOR, M, reference, sine
from helpers.shooting import scipy_limit_cycle

T = 2 * math.pi


def _rhs(t, s, amplitude):
    u, w, th, x, y, phi, phi_dot = s
    tau = amplitude * math.sin(t)
    return [B * w * w - C / M * u, (-M * B * u * w + tau) / ALPHA, w,
            u * math.cos(th) - w * B * math.sin(th), u * math.sin(th) + w * B * math.cos(th),
            phi_dot, -tau / I_ROTOR]


def _period(amplitude, start, points=4096):
    """Samples over [start, start + T] of the run from rest (periodic trapezoid weights)."""
    sol = solve_ivp(_rhs, (0, start + T), np.zeros(7), method="DOP853", rtol=1e-12,
                    atol=1e-14, dense_output=True, args=(amplitude,))
    t = start + np.arange(points + 1) * (T / points)
    s = sol.sol(t)
    tau = amplitude * np.sin(t)
    omega_rate = (-M * B * s[0] * s[1] + tau) / ALPHA
    return t, s, tau, omega_rate


def _integral(t, f):
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


def test_dissipation_sign_in_10_11():
    """On the limit cycle int (tau w - c u^2) dt = 0 over a period, the paper's (10)-(11)
    -int (I_r phi'' w - c u^2) dt = int (tau w + c u^2) dt is not."""
    t, s, tau, _ = _period(2.0, 40 * T)
    u, w = s[0], s[1]
    supplied, dissipated = _integral(t, tau * w), _integral(t, C * u * u)
    assert supplied - dissipated == pytest.approx(0.0, abs=1e-8 * dissipated)
    printed = -_integral(t, -tau * w - C * u * u)         # I_r phi'' = -tau
    assert printed == pytest.approx(2 * dissipated, rel=1e-8)
    assert dissipated > 0.1


def test_rotor_inertia_in_the_boundary_term_of_10():
    """int I_r phi' w' dt = I_r phi' w | - int I_r phi'' w dt (by parts); the paper's
    boundary term phi' w | lacks the I_r (visible off the cycle, in the transient)."""
    t, s, tau, omega_rate = _period(2.0, 3.0)
    w, phi_dot = s[1], s[6]
    phi_ddot = -tau / I_ROTOR
    lhs = _integral(t, I_ROTOR * phi_dot * omega_rate)
    boundary = phi_dot[-1] * w[-1] - phi_dot[0] * w[0]
    rest = _integral(t, I_ROTOR * phi_ddot * w)
    assert lhs == pytest.approx(I_ROTOR * boundary - rest, rel=1e-7, abs=1e-9)
    assert abs(lhs - (boundary - rest)) > 1e-2 * abs(boundary)


def _projections(uc, au, bu, aw, bw, amplitude, m, b, c, alpha, n=256):
    t = np.arange(n) * (T / n)
    u = uc + au * np.sin(2 * t) + bu * np.cos(2 * t)
    w = aw * np.sin(t) + bw * np.cos(t)
    fu = b * w * w - c / m * u
    fw = (-m * b * u * w + amplitude * np.sin(t)) / alpha
    mean = lambda f: float(np.mean(f))  # noqa: E731
    return {"u0": mean(fu), "us2": 2 * mean(fu * np.sin(2 * t)), "uc2": 2 * mean(fu * np.cos(2 * t)),
            "ws1": 2 * mean(fw * np.sin(t)), "wc1": 2 * mean(fw * np.cos(t))}


def test_coefficients_of_the_expansion_before_13():
    """The Fourier coefficients of (6)-(7) under the ansatz (14)-(15), generic parameters
    (m != 1 so that a missing m shows): what is printed before (13) is not what (16a-e) use."""
    rng = np.random.default_rng(7)
    uc, au, bu, aw, bw = rng.uniform(-1, 1, 5)
    amplitude, m, b, c, inertia, rotor = 1.7, 2.0, 0.7, 0.3, 1.1, 0.4
    alpha = inertia + rotor + m * b * b
    p = _projections(uc, au, bu, aw, bw, amplitude, m, b, c, alpha)
    # corrected: the expansion is of 2 m u' and 2 alpha w' (as (16a)-(16e) use)
    assert 2 * m * p["u0"] == pytest.approx(aw**2 * b * m + bw**2 * b * m - 2 * c * uc, abs=1e-12)
    assert 2 * m * p["us2"] == pytest.approx(2 * aw * bw * b * m - 2 * au * c, abs=1e-12)
    assert 2 * m * p["uc2"] == pytest.approx(-aw**2 * b * m + bw**2 * b * m - 2 * bu * c, abs=1e-12)
    assert 2 * alpha * p["ws1"] == pytest.approx(
        -au * bw * b * m + aw * bu * b * m - 2 * aw * b * m * uc + 2 * amplitude, abs=1e-12)
    assert 2 * alpha * p["wc1"] == pytest.approx(
        -au * aw * b * m - bu * bw * b * m - 2 * bw * b * m * uc, abs=1e-12)
    # as printed before (13): "u' = ...", the sin 2 term without m, the w' terms over alpha
    # with A_u u_c (for A_w u_c) and B_u b_2 (b_2 = 0) for B_u B_w
    assert p["u0"] != pytest.approx(aw**2 * b * m + bw**2 * b * m - 2 * c * uc, abs=1e-3)
    assert 2 * m * p["us2"] != pytest.approx(2 * aw * bw * b - 2 * au * c, abs=1e-3)
    assert p["ws1"] != pytest.approx(
        (-au * bw * b * m + aw * bu * b * m - 2 * au * b * m * uc + 2 * amplitude) / alpha, abs=1e-3)
    assert p["wc1"] != pytest.approx((-au * aw * b * m - 2 * bw * b * m * uc) / alpha, abs=1e-3)
    # the direct derivative of (14) has 2 Omega A_u cos 2 Omega t, not 2 Omega A_w
    t, h = np.arange(256) * (T / 256), 1e-5
    u = lambda t: uc + au * np.sin(2 * t) + bu * np.cos(2 * t)  # noqa: E731
    du = (u(t + h) - u(t - h)) / (2 * h)
    assert 2 * float(np.mean(du * np.cos(2 * t))) == pytest.approx(2 * au, abs=1e-8)
    assert 2 * float(np.mean(du * np.sin(2 * t))) == pytest.approx(-2 * bu, abs=1e-8)


def test_threshold_of_section_3_1_item_4_is_A_over_mb():
    """w' < 0 for u w > |A|/(m b) (from (7)); the printed I_r A/(m b) is not enough: at
    u w = 1.2 > I_r A/(m b) = 1 and sin(Omega t) = 1 the FMU's w still grows."""
    amplitude = 2.0
    assert I_ROTOR * amplitude / (M * B) < 1.2 < amplitude / (M * B)
    with open_plant() as plant:
        for (u, w), grows in (((1.2, 1.0), True), ((2.2, 1.0), False)):
            plant.reset(initial_state=(u, w))
            plant.step(1e-4, amplitude)               # tau = A sin(Omega t) at its peak
            assert bool(plant.outputs()[1] > w) is grows, (u, w)


def test_vnet_star_0_20049_is_the_window_value_near_52_s():
    """The paper's v*_net = 0.20049 is not the converged net speed (0.200007 at A = -1.1403,
    the exact cycle); the windowed (12) over [t2 - T, t2] from rest last equals it at
    t2 ~ 52 s and stays within 2e-4 of the limit after 60 s (1e-5 after 90 s)."""
    limit = scipy_limit_cycle(-1.1403, 1.0)["vnet"]
    assert abs(limit - 0.200007) < 1e-6
    assert abs(0.20049 - limit) > 4e-4
    dt = 0.01
    t = np.arange(0.0, 120.0 + dt / 2, dt)
    s = reference(t, sine(-1.1403, 1.0))
    n = int(round(T / dt))
    t2 = t[n:]
    x0, y0 = np.interp(t2 - T, t, s[:, 3]), np.interp(t2 - T, t, s[:, 4])
    window = np.hypot(s[n:, 3] - x0, s[n:, 4] - y0) / T
    crossings = t2[1:][np.diff(np.sign(window - 0.20049)) != 0]
    assert 50.0 < crossings[-1] < 55.0
    assert np.max(np.abs(window[t2 >= 60.0] - limit)) < 2e-4
    assert np.max(np.abs(window[t2 >= 90.0] - limit)) < 1e-5
