"""Issue 9, items 8-10: small-amplitude shooting converges (real points, no tolerance
touched), closed paths are sign changes only, and a non-converged limit cycle exits 2."""
from __future__ import annotations

import json

import numpy as np
import pytest

from harness.analysis.limit_cycle import DEFAULT_TOLERANCE, find_limit_cycle
from harness.fmu import open_plant
from harness.sweeps import closed_path_amplitudes
from helpers.processes import sleigh
from helpers.shooting import scipy_limit_cycle

LOG_AMPLITUDES = [float(a) for a in np.logspace(-4, np.log10(40.0), 61)]


@pytest.fixture(scope="module")
def plant(fmu_path):
    with open_plant(fmu_path) as p:
        yield p


@pytest.mark.parametrize("omega", [1.0, 0.5, 2.0])
def test_every_log_spaced_amplitude_converges(plant, omega):
    """Was: 11 of 61 failed at Omega = 1 (A ~ 6e-4 .. 6.3e-3), 10 at 0.5, 13 at 2."""
    failed = [a for a in LOG_AMPLITUDES
              if not find_limit_cycle(a, omega, plant=plant, with_hb_error=False).converged]
    assert failed == []


@pytest.mark.parametrize("amplitude, omega", [(6.9e-4, 1.0), (2.5e-3, 1.0), (5.9e-3, 1.0),
                                              (1e-3, 0.5), (0.01, 2.0)])
def test_small_amplitude_cycles_match_independent_scipy_shooting(plant, amplitude, omega):
    ours = find_limit_cycle(amplitude, omega, plant=plant, with_hb_error=False)
    ref = scipy_limit_cycle(amplitude, omega, relative=True)
    assert ours.converged and ours.residual <= DEFAULT_TOLERANCE
    assert ours.u0 == pytest.approx(ref["u0"], rel=1e-6)
    assert ours.vnet_signed == pytest.approx(ref["vnet_signed"], rel=1e-6)


def test_cli_sweep_and_closed_paths_at_small_amplitudes(tmp_path):
    spec = ",".join(repr(a) for a in LOG_AMPLITUDES)
    proc = sleigh("sweep", "--amplitude", spec, "--omega", "1", "--out", "out", "--workers", "1",
                  "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert (summary["converged"], summary["failed"]) == (61, 0)
    proc = sleigh("closed-paths", "--omega", "1", "--max-amplitude", "0.1", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr  # was: "did not converge", exit 2
    assert json.loads(proc.stdout) == {"amplitudes": []}


@pytest.mark.parametrize("omega, max_amplitude", [(1e300, 200.0), (1.0, 1e-300)])
def test_exact_zeros_are_not_closed_paths(plant, omega, max_amplitude):
    """Was: every grid amplitude (Omega = 1e300), or all 40 (max 1e-300)."""
    assert closed_path_amplitudes(omega, max_amplitude, plant=plant, grid_points=40) == ()


def test_the_paper_closed_paths_are_unchanged(plant):
    roots = closed_path_amplitudes(1.0, 200.0, plant=plant)
    assert [round(r, 4) for r in roots] == [16.8158, 175.4128]


def test_a_limit_cycle_that_does_not_converge_exits_2_with_its_json(tmp_path):
    proc = sleigh("limit-cycle", "--amplitude", "1e12", "--omega", "1", "--json", cwd=tmp_path)
    assert proc.returncode == 2  # was 0
    result = json.loads(proc.stdout)
    assert result["converged"] is False and result["u0"] is None
    err = proc.stderr.strip().splitlines()
    assert err == ["sleigh limit-cycle: error: the limit cycle at A = 1000000000000.0, "
                   "Omega = 1.0 did not converge (residual inf)"]
    ok = sleigh("limit-cycle", "--amplitude", "2", "--omega", "1", "--json", cwd=tmp_path)
    assert ok.returncode == 0 and json.loads(ok.stdout)["converged"] is True
