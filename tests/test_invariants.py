"""Invariants along a co-simulation trajectory (built-in forcing A = 2, Omega = 1):

* the nonholonomic constraint (2), -xdot sin(theta) + ydot cos(theta) - b omega = 0,
  from the FMU's own derivatives (der(x), der(y); fmi2GetRealOutputDerivatives)
  and, independently, from finite differences of the sampled positions;
* the energy balance (9), KE(t) - KE(0) = int(I_r phidot phiddot + I_r phidot
  omegadot - c u^2) dt with phiddot = -tau_total / I_r, by Gauss-Legendre
  quadrature over communication points placed on the Gauss nodes;
* kinetic_energy against paper (1) evaluated here from the states;
* constraint_force against m times the lateral acceleration of the centre of
  mass, -xddot sin(theta) + yddot cos(theta), from finite differences.

Every formula on the test side is typed in from the paper, not taken from the
FMU, and each test runs for the paper's parameters and for a deliberately
non-symmetric set (so that m, I, b, c cannot be confused with 1 or each other).
"""
from __future__ import annotations

import numpy as np
import pytest

from helpers.fmu_host import VR, make_host

A, OMEGA = 2.0, 1.0
PAPER = {"m": 1.0, "I": 1.0, "I_r": 0.5, "b": 1.0, "c": 0.5}
ODD = {"m": 1.7, "I": 0.8, "I_r": 0.3, "b": 0.6, "c": 0.9}
PARAMETER_SETS = {"paper": PAPER, "odd": ODD}

OUT = ["u", "omega", "theta", "x", "y", "phi", "phi_dot", "der(x)", "der(y)", "der(omega)",
       "der(phi_dot)", "kinetic_energy", "constraint_force"]
COL = {n: i for i, n in enumerate(OUT)}


def torque(t):
    return A * np.sin(OMEGA * t)


def paper_kinetic_energy(p, u, w, phi_dot):
    """Paper (1)."""
    return (0.5 * p["m"] * (u**2 + p["b"]**2 * w**2) + 0.5 * p["I"] * w**2
            + 0.5 * p["I_r"] * (w + phi_dot)**2)


def output_derivatives(host, names):
    """fmi2GetRealOutputDerivatives, order 1, of the named outputs."""
    return np.array(host.fmu.getRealOutputDerivatives([VR[k] for k in names], [1] * len(names)))


def sample(unzipped, md, p, times):
    """Step a CS instance (the FMU's default tolerances) through `times`
    (variable communication steps); outputs and d(x, y)/dt at each."""
    start = dict(p, forcing_amplitude=A, forcing_frequency=OMEGA)
    host = make_host(unzipped, md, start=start)
    rows, dxy = [], []
    try:
        for k, t in enumerate(times):
            if k > 0:
                host.fmu.doStep(currentCommunicationPoint=times[k - 1],
                                communicationStepSize=t - times[k - 1])
            rows.append(host.get(*OUT))
            dxy.append(output_derivatives(host, ["x", "y"]))
        assert host.errors() == []
    finally:
        host.free()
    return np.array(rows), np.array(dxy)


# --------------------------------------------------------------- the grids

T_END, PANEL, NODES = 20.0, 0.5, 8
GL_X, GL_W = np.polynomial.legendre.leggauss(NODES)


def gauss_grid():
    """Panel ends and the Gauss-Legendre nodes inside each panel, in order."""
    edges = np.arange(0.0, T_END + PANEL / 2, PANEL)
    times = [edges[0]]
    for a, b in zip(edges[:-1], edges[1:]):
        times.extend(0.5 * (a + b) + 0.5 * (b - a) * GL_X)
        times.append(b)
    return np.array(times), edges


@pytest.fixture(scope="module", params=list(PARAMETER_SETS))
def gauss_run(request, unzipped, model_description):
    p = PARAMETER_SETS[request.param]
    times, edges = gauss_grid()
    rows, dxy = sample(unzipped, model_description, p, times)
    return p, times, edges, rows, dxy


FD_STEP = 0.01


@pytest.fixture(scope="module", params=list(PARAMETER_SETS))
def uniform_run(request, unzipped, model_description):
    p = PARAMETER_SETS[request.param]
    times = FD_STEP * np.arange(int(round(T_END / FD_STEP)) + 1)
    rows, _ = sample(unzipped, model_description, p, times)
    return p, times, rows


def d1(f, h):
    """Fourth-order central first difference at the interior points [2:-2]."""
    return (f[:-4] - 8 * f[1:-3] + 8 * f[3:-1] - f[4:]) / (12 * h)


def d2(f, h):
    """Fourth-order central second difference at the interior points [2:-2]."""
    return (-f[:-4] + 16 * f[1:-3] - 30 * f[2:-2] + 16 * f[3:-1] - f[4:]) / (12 * h * h)


# --------------------------------------------------------------- the tests

def test_constraint_holds_for_the_fmu_derivatives(gauss_run):
    """(2) from der(x), der(y) (getReal of VRs 11, 12) and from
    fmi2GetRealOutputDerivatives(x, y; order 1): zero to rounding."""
    p, _, _, rows, dxy = gauss_run
    th, w = rows[:, COL["theta"]], rows[:, COL["omega"]]
    for xdot, ydot in ((rows[:, COL["der(x)"]], rows[:, COL["der(y)"]]), (dxy[:, 0], dxy[:, 1])):
        residual = -xdot * np.sin(th) + ydot * np.cos(th) - p["b"] * w
        print("constraint residual (FMU derivatives):", np.max(np.abs(residual)))
        assert np.max(np.abs(residual)) < 1e-12
    # the two routes to the velocity agree, and the lateral velocity is not trivial
    assert np.allclose(dxy, rows[:, [COL["der(x)"], COL["der(y)"]]], rtol=1e-15, atol=0)
    assert np.max(np.abs(p["b"] * w)) > 0.3


def test_constraint_holds_for_finite_differences_of_the_positions(uniform_run):
    """(2) with xdot, ydot from 4th-order central differences of the sampled
    x, y (h = 0.01): truncation ~h^4 |x^(5)|/30 and integrator noise ~1e-12/h
    bound it well below 1e-7, while b*omega itself is O(1)."""
    p, times, rows = uniform_run
    xdot, ydot = d1(rows[:, COL["x"]], FD_STEP), d1(rows[:, COL["y"]], FD_STEP)
    th, w = rows[2:-2, COL["theta"]], rows[2:-2, COL["omega"]]
    residual = -xdot * np.sin(th) + ydot * np.cos(th) - p["b"] * w
    print("constraint residual (finite differences):", np.max(np.abs(residual)))
    assert np.max(np.abs(residual)) < 1e-7
    # the longitudinal part is u: the velocity reconstruction as a whole
    along = xdot * np.cos(th) + ydot * np.sin(th) - rows[2:-2, COL["u"]]
    assert np.max(np.abs(along)) < 1e-7


def test_kinetic_energy_output_is_paper_1(gauss_run):
    p, _, _, rows, _ = gauss_run
    ke = paper_kinetic_energy(p, rows[:, COL["u"]], rows[:, COL["omega"]], rows[:, COL["phi_dot"]])
    err = np.max(np.abs(rows[:, COL["kinetic_energy"]] - ke) / np.maximum(ke, 1e-300))
    print("kinetic_energy vs paper (1), relative:", err)
    assert err < 1e-14
    assert np.max(ke) > 0.5


def test_derivative_outputs_are_the_paper_equations(gauss_run):
    """der(omega) and der(phi_dot), used in the energy integrand below, against
    (5) and phiddot = -tau_total/I_r typed in here."""
    p, times, _, rows, _ = gauss_run
    u, w = rows[:, COL["u"]], rows[:, COL["omega"]]
    alpha = p["I"] + p["I_r"] + p["m"] * p["b"]**2
    w_dot = (-p["m"] * p["b"] * u * w + torque(times)) / alpha
    assert np.max(np.abs(rows[:, COL["der(omega)"]] - w_dot)) < 1e-14
    assert np.max(np.abs(rows[:, COL["der(phi_dot)"]] + torque(times) / p["I_r"])) < 1e-13


def test_energy_balance_9(gauss_run):
    """KE(t) - KE(0) = int_0^t (I_r phidot phiddot + I_r phidot omegadot - c u^2),
    at every panel end up to t = 20, by 8-point Gauss-Legendre per 0.5 s panel
    (quadrature error far below 1e-12); what is left is the integrator's
    (rel_tol 1e-10: measured ~1e-10)."""
    p, times, edges, rows, _ = gauss_run
    u, w, phi_dot = rows[:, COL["u"]], rows[:, COL["omega"]], rows[:, COL["phi_dot"]]
    phi_ddot = -torque(times) / p["I_r"]
    w_dot = rows[:, COL["der(omega)"]]
    integrand = p["I_r"] * phi_dot * phi_ddot + p["I_r"] * phi_dot * w_dot - p["c"] * u**2
    ke = paper_kinetic_energy(p, u, w, phi_dot)
    stride = NODES + 1
    ends = np.arange(0, len(times), stride)          # indices of the panel ends
    assert np.allclose(times[ends], edges)
    panels = [0.5 * PANEL * np.dot(GL_W, integrand[e + 1:e + 1 + NODES]) for e in ends[:-1]]
    work = np.concatenate([[0.0], np.cumsum(panels)])
    gap = (ke[ends] - ke[0]) - work
    print("energy balance: max |KE(t)-KE(0) - integral| =", np.max(np.abs(gap)),
          " max KE =", np.max(ke), " max |integral| =", np.max(np.abs(work)))
    assert np.max(np.abs(gap)) < 1e-8
    # the balance is not trivially satisfied: both sides move by O(1)
    assert np.max(np.abs(work)) > 0.5
    # and a wrong damping law would break it
    wrong = np.concatenate([[0.0], np.cumsum(
        [0.5 * PANEL * np.dot(GL_W, (integrand + 0.01 * p["c"] * u**2)[e + 1:e + 1 + NODES])
         for e in ends[:-1]])])
    assert np.max(np.abs((ke[ends] - ke[0]) - wrong)) > 1e-4


def test_constraint_force_is_mass_times_lateral_acceleration(uniform_run):
    """lambda = m (-xddot sin(theta) + yddot cos(theta)), with the centre of
    mass acceleration from 4th-order second differences of the sampled x, y
    (h = 0.01): truncation ~h^4|x^(6)|/90 and integrator noise ~1e-12/h^2
    keep it near 1e-8, against forces of O(1)."""
    p, times, rows = uniform_run
    xdd, ydd = d2(rows[:, COL["x"]], FD_STEP), d2(rows[:, COL["y"]], FD_STEP)
    th = rows[2:-2, COL["theta"]]
    lateral = -xdd * np.sin(th) + ydd * np.cos(th)
    force = rows[2:-2, COL["constraint_force"]]
    err = np.max(np.abs(force - p["m"] * lateral))
    print("constraint_force vs m * lateral acceleration:", err, " max |force| =",
          np.max(np.abs(force)))
    assert err < 2e-7
    assert np.max(np.abs(force)) > 0.3
