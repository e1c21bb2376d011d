"""An independent limit-cycle shooting with scipy (DOP853, rtol 1e-12), no harness code."""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

M, I_BODY, I_ROTOR, B, C = 1.0, 1.0, 0.5, 1.0, 0.5
ALPHA = I_BODY + I_ROTOR + M * B**2




def _rhs(t, s, amplitude, omega):
    u, w, th = s[0], s[1], s[2]
    tau = amplitude * math.sin(omega * t)
    return [B * w * w - (C / M) * u, (-M * B * u * w + tau) / ALPHA, w,
            u * math.cos(th) - w * B * math.sin(th), u * math.sin(th) + w * B * math.cos(th)]


def _flow(state, amplitude, omega, t_end, t_eval=None):
    sol = solve_ivp(_rhs, (0.0, t_end), state, method="DOP853", rtol=1e-12, atol=1e-14,
                    args=(amplitude, omega), t_eval=t_eval)
    assert sol.success, sol.message
    return sol


def scipy_limit_cycle(amplitude: float, omega: float, relative: bool = False) -> dict:
    """u_0, |v_net| and signed v_net by scipy: settle 4 periods, Newton on P(x) - x.

    ``relative``: stop on ``max|r| < 1e-13 max|x|`` instead of ``1e-13`` (for the small
    states of small amplitudes, where the absolute test stops at the transient)."""
    period = 2 * math.pi / omega

    def period_map(x):
        return _flow([x[0], x[1], 0, 0, 0], amplitude, omega, period).y[:2, -1]

    x = _flow([0, 0, 0, 0, 0], amplitude, omega, 4 * period).y[:2, -1]
    for _ in range(12):
        r = period_map(x) - x
        if np.max(np.abs(r)) < 1e-13 * (np.max(np.abs(x)) if relative else 1.0):
            break
        h = 1e-6 * max(1.0, np.max(np.abs(x)))
        jac = np.column_stack([(period_map(x + h * e) - period_map(x - h * e)) / (2 * h)
                               for e in np.eye(2)]) - np.eye(2)
        x = x - np.linalg.solve(jac, r)
    n = 512
    t = np.arange(n + 1) * (period / n)
    s = _flow([x[0], x[1], 0, 0, 0], amplitude, omega, period, t_eval=t).y
    heading = (np.sum(s[2, 1:-1]) + 0.5 * (s[2, 0] + s[2, -1])) / n
    dx, dy = s[3, -1] - s[3, 0], s[4, -1] - s[4, 0]
    return {"u0": float(np.mean(s[0, :-1])), "vnet": math.hypot(dx, dy) / period,
            "vnet_signed": (dx * math.cos(heading) + dy * math.sin(heading)) / period,
            "initial_state": [float(x[0]), float(x[1])]}


def _turning_rhs(t, s, amplitude, omega, bias):
    u, w, th = s[0], s[1], s[2]
    tau = amplitude * math.sin(omega * t) + bias
    return [B * w * w - (C / M) * u, (-M * B * u * w + tau) / ALPHA, w,
            u * math.cos(th) - w * B * math.sin(th), u * math.sin(th) + w * B * math.cos(th)]


def scipy_turning_orbit(amplitude: float, omega: float, bias: float) -> dict:
    """The orbit under A sin(Omega t) + T_b by scipy (DOP853, rtol 1e-13): settle, Newton on
    P(x) - x, then one period from theta = x = y = 0.  ``yaw_rate_mean`` = dtheta / T and
    ``radius`` = |d| / (2 |sin(dtheta / 2)|) from the period's rotation and displacement."""
    period = 2 * math.pi / omega

    def flow(state, t_end):
        sol = solve_ivp(_turning_rhs, (0.0, t_end), state, method="DOP853", rtol=1e-13,
                        atol=1e-15, args=(amplitude, omega, bias))
        assert sol.success, sol.message
        return sol.y[:, -1]

    def period_map(x):
        return flow([x[0], x[1], 0, 0, 0], period)[:2]

    x = flow([0, 0, 0, 0, 0], 8 * period)[:2]
    for _ in range(20):
        r = period_map(x) - x
        if np.max(np.abs(r)) < 1e-14 * np.max(np.abs(x)):
            break
        h = 1e-6 * max(1.0, np.max(np.abs(x)))
        jac = np.column_stack([(period_map(x + h * e) - period_map(x - h * e)) / (2 * h)
                               for e in np.eye(2)]) - np.eye(2)
        x = x - np.linalg.solve(jac, r)
    end = flow([x[0], x[1], 0, 0, 0], period)
    dtheta, dx, dy = end[2], end[3], end[4]
    return {"yaw_rate_mean": dtheta / period,
            "radius": math.hypot(dx, dy) / (2 * abs(math.sin(dtheta / 2))),
            "vnet": math.hypot(dx, dy) / period, "initial_state": [float(x[0]), float(x[1])]}


def scipy_monodromy(amplitude: float, omega: float, state) -> np.ndarray:
    """dP/dx at the cycle state ``(u, w)`` by central differences of the scipy period map
    (DOP853, rtol 1e-12; step 1e-6 max(1, |x|)): M[i, j] = dP_i / dx_j."""
    period = 2 * math.pi / omega
    x = np.asarray(state, dtype=float)
    h = 1e-6 * max(1.0, float(np.max(np.abs(x))))

    def period_map(y):
        return _flow([y[0], y[1], 0, 0, 0], amplitude, omega, period).y[:2, -1]

    return np.column_stack([(period_map(x + h * e) - period_map(x - h * e)) / (2 * h)
                            for e in np.eye(2)])
