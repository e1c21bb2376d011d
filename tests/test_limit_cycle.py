"""The exact limit cycle (harness.limit_cycle) against an independent scipy shooting.

The reference here re-states the reduced equations (paper (4)-(8)) and finds the
period-T fixed point with its own Newton iteration on solve_ivp(DOP853) flows; it shares
no code with the FMU or the harness.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from harness.cli import main
from harness.analysis.limit_cycle import (LimitCycleError, find_limit_cycle, half_peak_to_peak,
                                 limit_cycle_samples, steady_path)
from harness.fmu import open_plant
from helpers.shooting import ALPHA, B, C, M, scipy_limit_cycle

@pytest.fixture(scope="module")
def plant(fmu_path):
    with open_plant(fmu_path) as p:
        yield p


@pytest.mark.parametrize("amplitude, omega", [(2.0, 1.0), (25.0, 3.0), (1.0, 20.0), (-7.5, 9.0)])
def test_matches_independent_scipy_shooting(plant, amplitude, omega):
    ours = find_limit_cycle(amplitude, omega, plant=plant, with_hb_error=False)
    ref = scipy_limit_cycle(amplitude, omega)
    assert ours.converged and ours.residual <= 1e-10
    assert ours.u0 == pytest.approx(ref["u0"], rel=1e-6)
    assert ours.vnet == pytest.approx(ref["vnet"], rel=1e-6)
    assert ours.vnet_signed == pytest.approx(ref["vnet_signed"], rel=1e-6)


def test_paper_case_a2_omega1(plant):
    """Section 4: A = 2, Omega = 1; e of (17) = 8.6e-3 in the paper, 8.70e-3 measured by
    the HB helper from a scipy run."""
    cycle = find_limit_cycle(2.0, 1.0, plant=plant)
    assert cycle.converged and cycle.residual <= 1e-10
    assert cycle.hb_error == pytest.approx(8.70e-3, abs=5e-5)
    assert cycle.hb_error == pytest.approx(8.6e-3, rel=0.03)
    assert cycle.u0 == pytest.approx(0.6342587, abs=1e-6)
    assert cycle.max_multiplier < 0.2
    assert abs(cycle.vnet_signed) == pytest.approx(cycle.vnet, rel=1e-9)
    assert cycle.periods >= 4 + 1


@pytest.mark.parametrize("amplitude, omega", [(2.0, 1.0), (1.0, 20.0), (40.0, 20.0), (3.0, 5.0)])
def test_multipliers_obey_liouville(plant, amplitude, omega):
    """det M = exp(int div f dt) = exp(-T (c/m + m b u_0 / alpha)) for the planar system."""
    cycle = find_limit_cycle(amplitude, omega, plant=plant, with_hb_error=False)
    period = 2 * math.pi / omega
    det = cycle.multipliers[0] * cycle.multipliers[1]
    expected = math.exp(-period * (C / M + M * B * cycle.u0 / ALPHA))
    assert abs(det) == pytest.approx(expected, rel=1e-6)
    assert cycle.max_multiplier == pytest.approx(max(abs(m) for m in cycle.multipliers))


def test_slow_multiplier_is_handled_by_newton(plant):
    """A = 1, Omega = 20: u is tiny, the slowest multiplier ~0.99995 (brute force hopeless)."""
    cycle = find_limit_cycle(1.0, 20.0, plant=plant, with_hb_error=False)
    assert cycle.converged and cycle.residual <= 1e-10
    assert 0.9999 < cycle.max_multiplier < 1.0
    assert cycle.periods < 100


def test_rest_point_is_exact(plant):
    cycle = find_limit_cycle(0.0, 2.0, plant=plant)
    assert cycle.converged
    assert (cycle.u0, cycle.vnet, cycle.vnet_signed, cycle.C_u, cycle.C_w) == (0, 0, 0, 0, 0)
    assert cycle.max_multiplier == 1.0
    assert sorted(abs(m) for m in cycle.multipliers) == pytest.approx(
        [math.exp(-C / M * math.pi), 1.0])


def test_feedforward_amplitude_gives_vnet_0_2(plant):
    """Section 5: A = -1.1403 was designed for v_net = 0.2; the exact cycle gives 0.200015
    (the paper's 0.20049 is from a finite simulation)."""
    cycle = find_limit_cycle(-1.1403253, 1.0, plant=plant, with_hb_error=False)
    assert cycle.vnet == pytest.approx(0.200015, abs=2e-6)


def test_failed_shooting_is_reported_not_guessed(plant):
    cycle = find_limit_cycle(2.0, 1.0, plant=plant, tol=1e-30)
    assert not cycle.converged
    assert all(math.isnan(v) for v in (cycle.u0, cycle.vnet, cycle.C_u, cycle.C_w))
    assert cycle.hb_error is None
    assert cycle.periods > 1000  # the fallbacks ran


def test_samples_close_on_the_cycle_and_paths(plant):
    cycle = find_limit_cycle(5.0, 1.0, plant=plant, with_hb_error=False)
    s = limit_cycle_samples(cycle, plant=plant, samples_per_period=128)
    assert s.t.size == 129 and s.t[-1] == pytest.approx(cycle.period)
    assert (s.u[-1], s.w[-1]) == pytest.approx(cycle.initial_state, abs=1e-9)
    assert np.mean(s.u[:-1]) == pytest.approx(cycle.u0, rel=1e-9)
    assert 0.5 * np.ptp(s.u) == pytest.approx(cycle.C_u, rel=1e-3)
    path = steady_path(5.0, 1.0, 3, plant=plant, samples_per_period=64)
    assert path.t[0] == pytest.approx(4 * cycle.period) and path.x.size == 3 * 64 + 1
    ring = steady_path(5.0, 1.0, 2, plant=plant, on_cycle=True, samples_per_period=64)
    moved = math.hypot(ring.x[64] - ring.x[0], ring.y[64] - ring.y[0]) / cycle.period
    assert moved == pytest.approx(cycle.vnet, rel=1e-8)


def test_half_peak_to_peak_is_spectrally_accurate():
    t = np.arange(64) * (2 * math.pi / 64)
    assert half_peak_to_peak(0.3 + 1.7 * np.sin(2 * t + 0.123)) == pytest.approx(1.7, rel=1e-10)
    assert half_peak_to_peak(np.zeros(16)) == 0.0


@pytest.mark.parametrize("kwargs, word", [({"amplitude": 1.0, "forcing_frequency": 0.0}, "omega"),
                                           ({"amplitude": math.nan, "forcing_frequency": 1.0}, "amplitude"),
                                           ({"amplitude": 1.0, "forcing_frequency": -2.0}, "-2.0")])
def test_bad_input_names_the_value(plant, kwargs, word):
    with pytest.raises(LimitCycleError, match=word):
        find_limit_cycle(plant=plant, **kwargs)


def test_cli_limit_cycle_json(capsys):
    assert main(["limit-cycle", "--amplitude", "2", "--omega", "1", "--json"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    result = json.loads(out[0])
    assert list(result) == ["u0", "C_u", "C_w", "vnet", "periods", "converged",
                            "multipliers", "hb_error"]
    assert result["converged"] is True
    assert result["u0"] == pytest.approx(0.6342587, abs=1e-6)
    assert all(len(m) == 2 for m in result["multipliers"])
    assert result["hb_error"] == pytest.approx(8.70e-3, abs=5e-5)


def test_cli_limit_cycle_details_add_keys_after_the_required_ones(capsys):
    assert main(["limit-cycle", "--amplitude", "2", "--omega", "1", "--json", "--details"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert list(result)[:8] == ["u0", "C_u", "C_w", "vnet", "periods", "converged",
                                "multipliers", "hb_error"]
    assert result["residual"] <= 1e-10
    assert result["vnet_signed"] == pytest.approx(result["vnet"], rel=1e-12)


def test_cli_limit_cycle_bad_omega_is_one_line(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["limit-cycle", "--amplitude", "2", "--omega", "0", "--json"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'0'" in err[0]


def test_the_closed_form_multipliers_are_the_eigenvalues():
    """The 2x2 monodromy's multipliers (roots of mu^2 - tr mu + det) against LAPACK's
    eigenvalues: real pairs, complex pairs, a double root, near-singular and Fig. 9-like
    contracting matrices; NaN entries give NaN multipliers, not an exception."""
    from harness.analysis.limit_cycle import _multipliers

    rng = np.random.default_rng(7)
    matrices = [rng.normal(size=(2, 2)) * 10.0 ** rng.uniform(-6, 1) for _ in range(300)]
    matrices += [np.array([[0.5, 0.0], [0.0, 0.5]]), np.array([[1.0, 1e-9], [0.0, 1.0 - 1e-12]]),
                 np.array([[0.0, -1.0], [1.0, 0.0]]), np.array([[1e-3, 0.2], [-0.1, 3e-3]])]
    for matrix in matrices:
        ours = _multipliers(matrix)
        lapack = sorted(np.linalg.eigvals(matrix), key=lambda z: (-abs(z), -z.real, -z.imag))
        scale = max(1.0, float(np.max(np.abs(matrix))))
        assert len(ours) == 2
        for mine, theirs in zip(ours, lapack):
            assert abs(mine - theirs) <= 1e-12 * scale, (matrix, ours, lapack)
        assert abs(ours[0] * ours[1] - np.linalg.det(matrix)) <= 1e-12 * scale ** 2
    assert all(math.isnan(abs(m)) for m in _multipliers(np.array([[math.nan, 0.0], [0.0, 1.0]])))


def test_half_peaks_of_several_signals_at_once_are_each_signals_own():
    """The sweep measures u and w in one FFT pair: each row's value is the bits of
    half_peak_to_peak on that row alone (resolved, unresolved and constant rows)."""
    from harness.analysis.limit_cycle import _half_peaks_to_peaks

    t = np.arange(256) * (2 * math.pi / 256)
    rows = np.vstack([0.3 + 1.7 * np.sin(t + 0.2) + 0.01 * np.cos(5 * t),
                      np.sign(np.sin(t)),            # a square wave: not resolved
                      np.full(256, 0.25),
                      np.exp(np.cos(t)) - 1.0])
    together = _half_peaks_to_peaks(rows)
    assert together == [half_peak_to_peak(row) for row in rows]
    assert together[0] == pytest.approx(half_peak_to_peak(0.3 + 1.7 * np.sin(t + 0.2)
                                                          + 0.01 * np.cos(5 * t)))
    assert together[2] == 0.0
    assert together[3] == pytest.approx(0.5 * (math.e - 1.0 / math.e), rel=1e-12)
