"""``sleigh continue``: pseudo-arclength continuation of the limit cycle through the FMU.

Checked against an independent scipy DOP853 shooting (tests/helpers/shooting.py), against
Liouville's formula for the multipliers, and (folds, period doublings, which the sleigh's
physical range does not have) on a closed-form map with both.
"""
from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from harness.analysis.continuation import CSV_COLUMNS, continue_fixed_points
from helpers.fold_map import FoldMap
from helpers.processes import sleigh
from helpers.shooting import ALPHA, B, C, M, scipy_limit_cycle

KEYS = ["points", "vnet_extrema", "vnet_zeros", "folds", "period_doublings", "max_multiplier_range"]


def _continue(tmp_path, *args: str, out: str = "out") -> tuple[dict, list[dict]]:
    proc = sleigh("continue", *args, "--out", out, "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    with open(tmp_path / out / "continuation.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    return result, rows


def test_the_closed_path_is_the_zero_of_an_independent_shooting(tmp_path):
    """The zero of the signed v_net at Omega = 1 near A = 16.82 (Fig. 12) against scipy's
    signed v_net at A -+ 1e-6 (the secant through them is exact to ~1e-12)."""
    result, rows = _continue(tmp_path, "--parameter", "amplitude", "--from", "16.5", "--to", "17",
                             "--omega", "1")
    assert list(result) == KEYS
    (zero,) = result["vnet_zeros"]
    below = scipy_limit_cycle(zero - 1e-6, 1.0)["vnet_signed"]
    above = scipy_limit_cycle(zero + 1e-6, 1.0)["vnet_signed"]
    assert below > 0.0 > above
    reference = zero - 1e-6 + 2e-6 * below / (below - above)
    assert abs(zero - reference) <= 1e-8
    assert result["folds"] == [] and result["period_doublings"] == []
    assert result["points"] == len(rows) and float(rows[-1]["parameter"]) == 17.0


def test_the_maximum_of_vnet_is_where_the_independent_vnet_peaks(tmp_path):
    """The first maximum of v_net at Omega = 1 (A ~ 5.838): the vertex of the parabola
    through scipy's v_net at A* and A* -+ 0.002, and no larger v_net on either side."""
    result, _ = _continue(tmp_path, "--parameter", "amplitude", "--from", "5", "--to", "7",
                          "--omega", "1")
    ((a_star, vnet),) = result["vnet_extrema"]
    delta = 0.002
    values = [scipy_limit_cycle(a_star + d, 1.0)["vnet"] for d in (-delta, 0.0, delta)]
    assert values[1] > values[0] and values[1] > values[2]
    c2, c1, _ = np.polyfit([-delta, 0.0, delta], values, 2)
    assert abs(-c1 / (2.0 * c2)) <= 1e-6
    assert vnet == pytest.approx(values[1], rel=1e-8)


def test_the_multipliers_at_every_branch_point_obey_liouville(tmp_path):
    """mu_1 mu_2 = det M = exp(-T (c/m + m b u_0 / alpha)) at every point of an Omega branch
    (continued downwards: --from > --to is a direction)."""
    result, rows = _continue(tmp_path, "--parameter", "forcing_frequency", "--from", "2", "--to", "1.5",
                             "--amplitude", "3")
    assert list(rows[0]) == list(CSV_COLUMNS)
    omegas = [float(r["parameter"]) for r in rows]
    assert omegas[0] == 2.0 and omegas[-1] == 1.5 and np.all(np.diff(omegas) < 0)
    largest = []
    for r in rows:
        mu = [complex(float(r["multiplier_1_re"]), float(r["multiplier_1_im"])),
              complex(float(r["multiplier_2_re"]), float(r["multiplier_2_im"]))]
        period = 2.0 * math.pi / float(r["parameter"])
        expected = math.exp(-period * (C / M + M * B * float(r["u0"]) / ALPHA))
        assert (mu[0] * mu[1]).real == pytest.approx(expected, rel=1e-5)
        largest.append(max(abs(m) for m in mu))
    assert result["max_multiplier_range"] == [min(largest), max(largest)]


def test_folds_and_period_doublings_are_located_on_a_map_that_has_them():
    """P(x; p) = (x1 + p - x1^2, x2/2) from p = 2 downwards: a period doubling at p = 1
    (multiplier -1), a fold at p = 0 (multiplier +1; the branch turns back), and the zero
    of x1 - 1/2 at p = 1/4.  The sleigh has neither event for A in [0.5, 2000] N m,
    Omega in [0.2, 30] rad/s (its multipliers stay in (-1e-8, 1))."""
    problem = FoldMap()
    branch = continue_fixed_points(problem, 2.0, -1.0, problem.first(2.0), max_points=80)
    assert not branch.reached_stop  # the branch turns at the fold and never reaches p = -1
    ((fold,), (doubling,)) = branch.folds, branch.period_doublings
    assert abs(fold.parameter) <= 1e-9
    assert doubling.parameter == pytest.approx(1.0, abs=1e-9)
    assert [z.parameter for z in branch.vnet_zeros] == [pytest.approx(0.25, abs=1e-9)]
    assert branch.points[-1].initial_state[0] < 0.0   # on the lower half after the fold
    assert fold.index > doubling.index


def test_an_existing_result_is_refused_without_overwrite(tmp_path):
    """An earlier DIR/continuation.png (either file) is refused before any work, unchanged;
    --overwrite replaces it by the branch's real PNG, with its CSV."""
    args = ("--parameter", "amplitude", "--from", "2", "--to", "2.5", "--omega", "1")
    out = tmp_path / "out"
    out.mkdir()
    png_path = out / "continuation.png"
    png_path.write_bytes(b"an earlier result")
    proc = sleigh("continue", *args, "--out", "out", "--json", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "continuation.png exists" in lines[0] and "--overwrite" in lines[0]
    assert png_path.read_bytes() == b"an earlier result" and list(out.iterdir()) == [png_path]
    proc = sleigh("continue", *args, "--out", "out", "--overwrite", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert png_path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out.iterdir()) == ["continuation.csv", "continuation.png"]
    assert (out / "continuation.csv").read_text().startswith(",".join(CSV_COLUMNS) + "\n")


@pytest.mark.parametrize("args, named", [
    (("--parameter", "amplitude", "--from", "3", "--to", "3", "--omega", "1"), "3.0"),
    (("--parameter", "amplitude", "--from", "nan", "--to", "3", "--omega", "1"), "'nan'"),
    (("--parameter", "amplitude", "--from", "1", "--to", "inf", "--omega", "1"), "'inf'"),
    (("--parameter", "amplitude", "--from", "1", "--to", "3"), "--omega"),
    (("--parameter", "amplitude", "--from", "1", "--to", "3", "--omega", "1", "--amplitude", "2"), "2.0"),
    (("--parameter", "forcing_frequency", "--from", "0", "--to", "3", "--amplitude", "1"), "0.0"),
    (("--parameter", "forcing_frequency", "--from", "1", "--to", "3"), "--amplitude"),
    (("--parameter", "torque", "--from", "1", "--to", "3", "--omega", "1"), "'torque'"),
    (("--parameter", "amplitude", "--from", "1", "--to", "3", "--omega", "-1"), "'-1'"),
], ids=["empty range", "nan", "inf", "no omega", "both fixed", "omega 0", "no amplitude",
        "unknown parameter", "negative omega"])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, named):
    proc = sleigh("continue", *args, "--out", "out", "--json", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], proc.stderr
    assert not (tmp_path / "out").exists()
