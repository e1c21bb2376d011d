"""Tests of the harmonic balance and feedforward modules against Fedonyuk & Tallapragada.

Paper: "Sinusoidal control and limit cycle analysis of the dissipative Chaplygin
sleigh", Sections 3-5: HB table after (16e), error (17), energy balance (18)-(19),
feedforward solve (23).  Run from /work/main (``PYTHONPATH=/work/main`` if needed).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from harness.analysis.feedforward import FeedforwardError, predicted_vnet, solve_feedforward
from harness.errors import HarmonicBalanceError
from harness.analysis.harmonic_balance import (
    HarmonicBalanceSolution,
    balance_jacobian,
    balance_residual,
    energy_balance,
    hb_error,
    limit_cycle_measures,
    solve_harmonic_balance,
)
from harness.parameters import SleighParameters

PAPER = SleighParameters()
PAPER_TABLE = (0.6341, 0.1103, 0.1071, 0.2069, -0.7689)  # (u_c, A_u, B_u, A_w, B_w), A=2, Omega=1
PAPER_FEEDFORWARD = (0.2106, 0.0466, 0.0208, -0.0400, 0.4571, -1.1403)  # (..., A), v_net=0.2
PAPER_E17 = 8.6e-3
ODD_PARAMS = SleighParameters(mass=1.7, inertia=0.8, rotor_inertia=0.3, wheel_offset=0.6, damping=0.9)


def paper_16(x: np.ndarray, amplitude: float, omega: float, p: SleighParameters) -> np.ndarray:
    """(16a)-(16e) typed in from the paper, as RHS - LHS (independent of the module)."""
    uc, au, bu, aw, bw = x
    m, b, c, al = p.mass, p.wheel_offset, p.damping, p.inertia + p.rotor_inertia + p.mass * p.wheel_offset**2
    return np.array(
        [
            aw**2 * b * m + bw**2 * b * m - 2 * c * uc - 0.0,
            (2 * aw * bw * b * m - 2 * au * c) - (-4 * m * omega * bu),
            (-(aw**2) * b * m + bw**2 * b * m - 2 * bu * c) - (4 * m * omega * au),
            (-au * bw * b * m + aw * bu * b * m - 2 * aw * b * m * uc + 2 * amplitude) - (-2 * al * omega * bw),
            (-au * aw * b * m - bu * bw * b * m - 2 * bw * b * m * uc) - (2 * al * omega * aw),
        ]
    )


def simulate(amplitude: float, omega: float, periods: int, p: SleighParameters = PAPER):
    """DOP853 (rtol 1e-12) of (6)-(8) and the reconstruction (4)-(5) from rest."""
    m, b, c, al = p.mass, p.wheel_offset, p.damping, p.alpha

    def rhs(t, y):
        u, w, th = y[0], y[1], y[2]
        return [
            b * w * w - c / m * u,
            (-m * b * u * w + amplitude * math.sin(omega * t)) / al,
            w,
            u * math.cos(th) - w * b * math.sin(th),
            u * math.sin(th) + w * b * math.cos(th),
        ]

    period = 2 * math.pi / omega
    return solve_ivp(
        rhs, (0.0, periods * period), [0.0] * 5, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True
    )


@pytest.fixture(scope="module")
def limit_cycle_a2():
    """Last of 60 periods at A=2, Omega=1: 4096 uniform samples (endpoint excluded)."""
    period = 2 * math.pi
    sol = simulate(2.0, 1.0, 60)
    t = 59 * period + np.arange(4096) * period / 4096
    u, w = sol.sol(t)[:2]
    return t, u, w


def first_harmonics(t: np.ndarray, u: np.ndarray, w: np.ndarray, omega: float = 1.0) -> np.ndarray:
    """(u_c, A_u, B_u, A_w, B_w) of sampled signals (trapezoid = exact-for-trig)."""
    return np.array(
        [
            u.mean(),
            2 * np.mean(u * np.sin(2 * omega * t)),
            2 * np.mean(u * np.cos(2 * omega * t)),
            2 * np.mean(w * np.sin(omega * t)),
            2 * np.mean(w * np.cos(omega * t)),
        ]
    )


def first_pairs(sol: HarmonicBalanceSolution) -> np.ndarray:
    return np.array([sol.u_c, sol.A_u, sol.B_u, sol.A_w, sol.B_w])


# --------------------------------------------------------------------------- HB, K = 1


def test_paper_table_k1():
    sol = solve_harmonic_balance(2.0, 1.0)
    np.testing.assert_array_equal(np.round(first_pairs(sol), 4), PAPER_TABLE)
    assert sol.iterations <= 4  # paper: 4 iterations (ours: 3 from the describing-function guess)
    assert sol.residual < 1e-12
    assert sol.C_u == pytest.approx(math.hypot(sol.A_u, sol.B_u))
    assert sol.C_w == pytest.approx(math.hypot(sol.A_w, sol.B_w))


def test_k1_satisfies_hand_written_16():
    sol = solve_harmonic_balance(2.0, 1.0)
    assert np.max(np.abs(paper_16(first_pairs(sol), 2.0, 1.0, PAPER))) < 1e-12
    sol = solve_harmonic_balance(3.0, 1.7, params=ODD_PARAMS)
    assert np.max(np.abs(paper_16(first_pairs(sol), 3.0, 1.7, ODD_PARAMS))) < 1e-12


def test_residual_is_16_for_general_m_and_the_fourier_balance_of_6_7():
    """Module residual == printed (16) == 2m x Fourier(6) and 2 alpha x Fourier(7), any x, m != 1."""
    rng = np.random.default_rng(1)
    p, amp, om = ODD_PARAMS, 1.3, 0.7
    for _ in range(5):
        x = rng.normal(size=5)
        np.testing.assert_allclose(balance_residual(x, amp, om, 1, p), paper_16(x, amp, om, p), atol=1e-13)
        # brute-force Fourier coefficients of the equation-of-motion defects on a fine grid
        t = np.arange(2000) * (2 * np.pi / om) / 2000
        uc, au, bu, aw, bw = x
        u = uc + au * np.sin(2 * om * t) + bu * np.cos(2 * om * t)
        ud = 2 * om * (au * np.cos(2 * om * t) - bu * np.sin(2 * om * t))
        w = aw * np.sin(om * t) + bw * np.cos(om * t)
        wd = om * (aw * np.cos(om * t) - bw * np.sin(om * t))
        d6 = p.wheel_offset * w**2 - p.damping / p.mass * u - ud
        d7 = (-p.mass * p.wheel_offset * u * w + amp * np.sin(om * t)) / p.alpha - wd
        fourier = np.array(
            [
                2 * p.mass * d6.mean(),
                2 * p.mass * 2 * np.mean(d6 * np.sin(2 * om * t)),
                2 * p.mass * 2 * np.mean(d6 * np.cos(2 * om * t)),
                2 * p.alpha * 2 * np.mean(d7 * np.sin(om * t)),
                2 * p.alpha * 2 * np.mean(d7 * np.cos(om * t)),
            ]
        )
        np.testing.assert_allclose(paper_16(x, amp, om, p), fourier, atol=1e-12)


@pytest.mark.parametrize("harmonics", [1, 3])
def test_analytic_jacobian_matches_finite_differences(harmonics):
    rng = np.random.default_rng(2)
    x = 0.5 * rng.normal(size=4 * harmonics + 1)
    amp, om = 1.7, 1.3
    jac = balance_jacobian(x, amp, om, harmonics, ODD_PARAMS)
    h = 1e-6
    fd = np.empty_like(jac)
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = h
        fd[:, j] = (
            balance_residual(x + e, amp, om, harmonics, ODD_PARAMS)
            - balance_residual(x - e, amp, om, harmonics, ODD_PARAMS)
        ) / (2 * h)
    np.testing.assert_allclose(jac, fd, rtol=1e-7, atol=1e-8)


# --------------------------------------------------------------------- energy (18)-(19)


def test_energy_balance_k1_matches_18_and_vanishes():
    sol = solve_harmonic_balance(2.0, 1.0)
    expected = 2.0 * sol.A_w - PAPER.damping * (sol.A_u**2 + sol.B_u**2 + 2 * sol.u_c**2)  # (18)
    assert energy_balance(sol, PAPER) == pytest.approx(expected, abs=1e-15)
    assert abs(energy_balance(sol, PAPER)) < 1e-12  # (19)


@pytest.mark.parametrize("harmonics", [2, 3, 5])
def test_energy_balance_vanishes_for_higher_k(harmonics):
    sol = solve_harmonic_balance(2.0, 1.0, harmonics)
    assert abs(energy_balance(sol, PAPER)) < 1e-12
    sol = solve_harmonic_balance(4.0, 0.8, harmonics, params=ODD_PARAMS)
    assert abs(energy_balance(sol, ODD_PARAMS)) < 1e-12


def test_energy_balance_identity_for_arbitrary_coefficients():
    """Delta E = 2<tau w - c u^2> = u_c R_0 + 1/2 sum_j x_j R_j (why it vanishes for every K)."""
    rng = np.random.default_rng(3)
    k, amp, om, p = 3, 2.2, 0.9, ODD_PARAMS
    x = rng.normal(size=4 * k + 1)
    sol = HarmonicBalanceSolution.from_coefficients(x, amplitude=amp, forcing_frequency=om)
    r = balance_residual(x, amp, om, k, p)
    assert energy_balance(sol, p) == pytest.approx(x[0] * r[0] + 0.5 * np.dot(x[1:], r[1:]), rel=1e-12)
    t = np.arange(512) * sol.period / 512
    direct = 2 * np.mean(amp * np.sin(om * t) * sol.w(t) - p.damping * sol.u(t) ** 2)
    assert energy_balance(sol, p) == pytest.approx(direct, rel=1e-12)


# ------------------------------------------------------------------ vs simulation, (17)


def test_higher_k_converges_to_simulated_limit_cycle(limit_cycle_a2):
    t, u, w = limit_cycle_a2
    ref = first_harmonics(t, u, w)
    errors = []
    for k in (1, 2, 3):
        sol = solve_harmonic_balance(2.0, 1.0, k)
        errors.append(np.max(np.abs(first_pairs(sol) - ref)))
    assert errors[0] < 5e-3  # K=1: ~3.0e-3
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-9  # K=3: ~1e-10
    sol3 = solve_harmonic_balance(2.0, 1.0, 3)
    assert np.max(np.abs(sol3.u(t) - u)) < 1e-5
    assert np.max(np.abs(sol3.w(t) - w)) < 1e-5


def test_hb_error_17(limit_cycle_a2):
    """Paper: e = 8.6e-3.  Converged value here 8.70e-3 (see report: 1.2 % above the paper)."""
    _, u, w = limit_cycle_a2
    e = hb_error(solve_harmonic_balance(2.0, 1.0), u, w)
    assert float(f"{e:.2g}") == 8.7e-3
    assert abs(e - PAPER_E17) < 0.15e-3  # within 1.7 % of the paper's value
    meas = limit_cycle_measures(u, w)
    assert meas.u_mean == pytest.approx(0.63426, abs=1e-5)
    e3 = hb_error(solve_harmonic_balance(2.0, 1.0, 3), u, w)
    assert e3 < 1e-2 * e


# ------------------------------------------------------------------------- theta, u, w


def test_series_evaluation_and_theta():
    sol = solve_harmonic_balance(2.0, 1.0, 2)
    t = np.linspace(0.0, sol.period, 1001)
    h = 1e-5
    np.testing.assert_allclose((sol.theta(t + h) - sol.theta(t - h)) / (2 * h), sol.w(t), atol=1e-8)
    grid = np.arange(256) * sol.period / 256
    assert abs(np.mean(sol.theta(grid))) < 1e-14
    assert np.mean(sol.u(grid)) == pytest.approx(sol.u_c, abs=1e-14)
    assert sol.theta(grid, theta_mean=0.3).mean() == pytest.approx(0.3, abs=1e-14)
    assert sol.u(np.zeros((2, 3))).shape == (2, 3)
    assert np.ndim(sol.w(0.5)) == 0
    assert sol.u_harmonics.shape == (2, 2) and sol.omega_harmonics.shape == (2, 2)


# ------------------------------------------------------------------------ feedforward


def test_feedforward_paper_numbers():
    ff = solve_feedforward(0.2, 1.0)
    got = np.array([ff.u_c, ff.A_u, ff.B_u, ff.A_w, ff.B_w, ff.amplitude])
    assert round(ff.amplitude, 4) == -1.1403
    # Paper values appear truncated: A_u = 0.046650 (prints 0.0466), B_w = 0.457188 (prints 0.4571).
    np.testing.assert_allclose(got, PAPER_FEEDFORWARD, atol=1e-4)
    assert ff.iterations <= 9  # paper: 9
    assert ff.residual < 1e-12
    assert ff.vnet == 0.2 and ff.vnet_predicted == pytest.approx(0.2, abs=1e-13)
    assert predicted_vnet(ff) == pytest.approx(0.2, abs=1e-13)
    assert abs(energy_balance(ff, PAPER)) < 1e-12
    # zero-mean heading => no lateral drift, so (23) is the full net speed (12)
    t = np.arange(512) * ff.period / 512
    assert abs(np.mean(ff.u(t) * np.sin(ff.theta(t)))) < 1e-14


def test_feedforward_sign_option():
    neg = solve_feedforward(0.2, 1.0, sign=-1)
    pos = solve_feedforward(0.2, 1.0, sign=+1)
    assert neg.amplitude < 0 < pos.amplitude
    assert pos.amplitude == pytest.approx(-neg.amplitude, rel=1e-13)
    np.testing.assert_allclose(pos.u_harmonics, neg.u_harmonics, atol=1e-14)
    np.testing.assert_allclose(pos.omega_harmonics, -neg.omega_harmonics, atol=1e-14)
    assert pos.u_c == pytest.approx(neg.u_c, abs=1e-14)


def test_feedforward_vnet_against_simulation():
    """Simulated net speed (12) for the solved A.  Paper reports v* = 0.20049; we get 0.200015."""
    ff = solve_feedforward(0.2, 1.0)
    sol = simulate(ff.amplitude, 1.0, 40)
    period = 2 * math.pi
    a, b = sol.sol(39 * period), sol.sol(40 * period)
    v_star = math.hypot(b[3] - a[3], b[4] - a[4]) / period
    assert abs(v_star - 0.2) < 5e-5
    ff3 = solve_feedforward(0.2, 1.0, harmonics=3)
    assert ff3.amplitude == pytest.approx(-1.14028, abs=1e-5)


# ----------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(amplitude=2.0, forcing_frequency=0.0),
        dict(amplitude=2.0, forcing_frequency=-1.0),
        dict(amplitude=2.0, forcing_frequency=float("nan")),
        dict(amplitude=float("inf"), forcing_frequency=1.0),
        dict(amplitude=float("nan"), forcing_frequency=1.0),
        dict(amplitude=2.0, forcing_frequency=1.0, harmonics=0),
        dict(amplitude=2.0, forcing_frequency=1.0, harmonics=1.5),
        dict(amplitude=2.0, forcing_frequency=1.0, harmonics=True),
        dict(amplitude=2.0, forcing_frequency=1.0, tol=0.0),
        dict(amplitude=2.0, forcing_frequency=1.0, initial_guess=[0.0, 1.0]),
        dict(amplitude=2.0, forcing_frequency=1.0, params=SleighParameters(damping=0.0)),
    ],
)
def test_hb_invalid_inputs(kwargs):
    with pytest.raises(HarmonicBalanceError) as info:
        solve_harmonic_balance(**kwargs)
    assert isinstance(info.value, ValueError) and "\n" not in str(info.value)


def test_hb_non_convergence_raises():
    with pytest.raises(HarmonicBalanceError, match="given guess"):
        solve_harmonic_balance(2.0, 1.0, initial_guess=[1.0] * 5, max_iterations=2)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(vnet=0.0, forcing_frequency=1.0),
        dict(vnet=-0.2, forcing_frequency=1.0),
        dict(vnet=float("nan"), forcing_frequency=1.0),
        dict(vnet=0.2, forcing_frequency=0.0),
        dict(vnet=0.2, forcing_frequency=float("inf")),
        dict(vnet=0.2, forcing_frequency=1.0, sign=0),
        dict(vnet=0.2, forcing_frequency=1.0, harmonics=0),
    ],
)
def test_feedforward_invalid_inputs(kwargs):
    with pytest.raises(FeedforwardError) as info:
        solve_feedforward(**kwargs)
    assert isinstance(info.value, ValueError) and "\n" not in str(info.value)


def test_feedforward_non_convergence_raises():
    with pytest.raises(FeedforwardError):
        solve_feedforward(0.2, 1.0, max_iterations=1)
