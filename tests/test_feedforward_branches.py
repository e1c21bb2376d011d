"""The branch-aware feedforward (issue 10): |v_net| of (12) as the target, the smallest |A|
of the requested sign, --exact against an independent scipy shooting (helpers.shooting),
the truncation estimate and its warning, and the unreachable target."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from harness.analysis.exact_feedforward import solve_exact_feedforward
from harness.analysis.feedforward import predicted_vnet, solve_feedforward
from harness.analysis.harmonic_balance import solve_harmonic_balance
from harness.errors import FeedforwardError

from helpers.paths import ROOT
from helpers.shooting import scipy_limit_cycle


def _sleigh(*args):
    return subprocess.run([sys.executable, "-m", "harness", *args], capture_output=True,
                          text=True, cwd=ROOT)


def test_target_above_the_first_maximum_takes_the_smallest_amplitude():
    ff = solve_feedforward(1.5, 1.0)
    # K = 1: the far branch (past the first closed path at |A| = 15.86), not A = -189.70
    assert -30.0 < ff.amplitude < -16.0
    assert ff.vnet_predicted == pytest.approx(1.5, abs=1e-12)
    assert ff.vnet_signed_predicted == pytest.approx(-1.5, abs=1e-12)
    # an independent scan of the K = 1 harmonic balance: no smaller |A| reaches 1.5 m/s
    guess = None
    for magnitude in np.linspace(0.2, abs(ff.amplitude) - 1e-3, 400):
        guess = solve_harmonic_balance(-magnitude, 1.0, initial_guess=guess)
        assert abs(predicted_vnet(guess)) < 1.5, magnitude
    # the old answer: the signed (23) is +1.5 near A = -189.7, 7x the torque
    old = solve_harmonic_balance(-189.70, 1.0)
    assert predicted_vnet(old) == pytest.approx(1.5, abs=2e-3)


def test_both_signs_give_the_same_speed_negative_is_the_default():
    negative, positive = solve_feedforward(1.5, 1.0), solve_feedforward(1.5, 1.0, sign=+1)
    assert negative.amplitude == pytest.approx(-positive.amplitude, rel=1e-12)
    assert solve_feedforward(0.2, 1.0).amplitude == pytest.approx(-1.1403, abs=5e-5)  # the paper's


@pytest.mark.parametrize("vnet", [0.2, 1.2, 1.5])
def test_exact_feedforward_against_independent_shooting(vnet):
    exact = solve_exact_feedforward(vnet, 1.0)
    assert abs(exact.vnet_exact - vnet) <= 1e-9
    independent = scipy_limit_cycle(exact.amplitude, 1.0)
    assert abs(independent["vnet"] - vnet) <= 1e-9
    # the truncation estimate is the exact v_net at the HB amplitude minus the target
    at_hb = scipy_limit_cycle(exact.hb.amplitude, 1.0)
    assert exact.truncation_estimate == pytest.approx(at_hb["vnet"] - vnet, abs=1e-9)


def test_exact_amplitude_is_the_smallest_on_the_exact_curve():
    exact = solve_exact_feedforward(1.5, 1.0)
    assert exact.amplitude == pytest.approx(-26.4, abs=0.05)        # the A ~ 26.4
    speeds = [scipy_limit_cycle(-a, 1.0)["vnet"]
              for a in np.linspace(0.5, abs(exact.amplitude) - 0.05, 25)]
    assert max(speeds) < 1.5


def test_cli_exact_json_and_no_warning_when_the_truncation_is_small():
    done = _sleigh("feedforward", "--vnet", "0.2", "--omega", "1", "--exact", "--json")
    assert done.returncode == 0 and done.stderr == ""
    result = json.loads(done.stdout)
    assert result["exact"] is True
    assert abs(result["vnet_simulated"] - 0.2) <= 1e-9
    assert abs(scipy_limit_cycle(result["A"], 1.0)["vnet"] - 0.2) <= 1e-9
    assert result["A_hb"] == pytest.approx(-1.14033, abs=1e-5)
    assert abs(result["truncation_estimate"]) < 0.01 * 0.2


def test_cli_warns_when_the_truncation_estimate_exceeds_one_percent():
    done = _sleigh("feedforward", "--vnet", "1.5", "--omega", "1", "--json")
    assert done.returncode == 0
    result = json.loads(done.stdout)
    assert -30 < result["A"] < -16
    assert result["truncation_estimate"] == pytest.approx(result["vnet_simulated"] - 1.5, abs=1e-12)
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sleigh feedforward: warning: harmonic-balance "
                                                   "truncation estimate")
    assert "use --exact" in lines[0]


def test_cli_unreachable_target_exits_2_with_one_line():
    done = _sleigh("feedforward", "--vnet", "50", "--omega", "1")
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("sleigh feedforward: error: feedforward solve (vnet=50, Omega=1, "
                               "K=1): |v_net| = 50 m/s is not reached for |A| <= 1000 N m (largest ")
    with pytest.raises(FeedforwardError, match="not reached"):
        solve_feedforward(1.5, 1.0, max_amplitude=10.0)
