"""The sweep's warm-started shooting: each grid point's Newton starts from its converged
neighbour on the grid line (secant predictor, Broyden updates from the neighbour's
monodromy), falling back to the path from rest where that fails.  Checked against the cold
shooting from rest and an independent scipy DOP853 shooting (tests/helpers/shooting.py), at
hard points too; the median periods of a real ``sleigh sweep``; the neighbour order; the
fallback."""
from __future__ import annotations

import csv
import statistics
from dataclasses import replace

import numpy as np
import pytest

from harness.analysis.limit_cycle import LimitCycle, extrapolated_guess, find_limit_cycle
from harness.sweeps import SweepGrid
from harness.sweeps.backends import FmuSource, compute_chunk
from harness.sweeps.blocks import WARM_BLOCK, Neighbours, warm_tasks
from helpers.processes import sleigh
from helpers.shooting import scipy_limit_cycle


@pytest.fixture(scope="module")
def plant(fmu_path):
    from harness.fmu.plant import open_plant

    with open_plant(fmu_path) as own:
        yield own


def _cold(plant, amplitude: float, forcing_frequency: float) -> LimitCycle:
    return find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False)


def _warm_along_omega(plant, amplitude: float, forcing_frequency: float, step: float) -> LimitCycle:
    """The cycle at (A, Omega) warm-started as a sweep does: from the cycles at Omega - 2 step
    and Omega - step (the second from the first), with the secant predictor."""
    first = _cold(plant, amplitude, forcing_frequency - 2 * step)
    second = find_limit_cycle(amplitude, forcing_frequency - step, plant=plant, with_hb_error=False,
                              guess=first)
    guess = extrapolated_guess(second, first, amplitude, forcing_frequency)
    return find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False, guess=guess)


@pytest.mark.parametrize("amplitude, forcing_frequency, step", [
    (40.0, 1.5, 0.5),      # large A, small Omega (strongly contracting, tiny multipliers)
    (1e-3, 1.5, 0.5),      # A ~ 1e-3: tiny state, a multiplier close to 1
    (12.0, 7.5, 0.5),
    (35.0, 20.0, 0.5),     # the grid's largest Omega
])
def test_warm_cycle_matches_the_cold_shooting_and_scipy(plant, amplitude, forcing_frequency, step):
    warm = _warm_along_omega(plant, amplitude, forcing_frequency, step)
    cold = _cold(plant, amplitude, forcing_frequency)
    assert warm.converged and cold.converged
    assert warm.periods < cold.periods
    ref = scipy_limit_cycle(amplitude, forcing_frequency, relative=True)
    for got in (warm, cold):
        assert got.u0 == pytest.approx(ref["u0"], rel=1e-6)
        assert got.vnet_signed == pytest.approx(ref["vnet_signed"], rel=1e-6, abs=1e-12)
    # The same fixed point to the shooting tolerance (1e-10 relative, a slow direction's
    # error included: Newton stops when its next correction is below tol too).
    scale = max(abs(v) for v in cold.initial_state)
    assert max(abs(a - b) for a, b in zip(warm.initial_state, cold.initial_state)) <= 1e-8 * scale
    assert warm.u0 == pytest.approx(cold.u0, rel=1e-8)
    # The multipliers (forward differences at the fixed point) against the cold central ones.
    assert abs(warm.max_multiplier - cold.max_multiplier) < 1e-6


def test_a_real_sweep_needs_at_most_8_periods_a_point_in_the_median(tmp_path):
    """On main (every point from rest, finite-difference Newton) the median is 25."""
    done = sleigh("sweep", "--amplitude", "4:24:6", "--omega", "1:10:19", "--workers", "1",
                  "--out", "out", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "out" / "sweep.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 6 * 19 and all(r["converged"] == "true" for r in rows)
    periods = [int(r["periods"]) for r in rows]
    assert statistics.median(periods) <= 8, periods
    # The first point of the sweep has no converged neighbour: it starts from rest, as every
    # point did before (its transient of 4 periods, then Newton: more than the warm points).
    assert periods[0] == find_limit_cycle(4.0, 1.0, with_hb_error=False).periods
    assert periods[0] > statistics.median(periods[1:])


def test_a_guess_comes_from_the_grid_line_extrapolated(plant):
    """Neighbours picks the nearer grid line and extrapolates along it; no cycle on the
    point's lines (the same A or the same Omega): no guess."""
    neighbours = Neighbours()
    a, omegas = 20.0, (3.0, 3.5)
    for w in omegas:
        neighbours.add(_cold(plant, a, w))
    assert neighbours.guess(21.0, 4.0) is None      # neither A = 21 nor Omega = 4 is held
    guess = neighbours.guess(a, 4.0)
    truth = np.array(_cold(plant, a, 4.0).initial_state)
    nearest = np.array(_cold(plant, a, 3.5).initial_state)
    assert guess.forcing_frequency == 3.5           # from the nearest, A's line
    assert np.max(np.abs(np.array(guess.initial_state) - truth)) < \
        0.2 * np.max(np.abs(nearest - truth))       # the secant predictor is much closer
    # Along Omega's line: a cycle at (19, 4.0) is nearer (relative) than (20, 3.5).
    neighbours.add(_cold(plant, 19.5, 4.0))
    assert neighbours.guess(a, 4.0).amplitude == 19.5


def test_a_tasks_rows_do_not_depend_on_what_the_worker_did_before(fmu_path):
    """Warm starts come from the task's own points: the same task gives the same rows, and
    a row not kept (a resumed sweep's warm chain) is solved but not returned."""
    source = FmuSource.from_path(fmu_path)
    chunk = [(10.0, w) for w in (2.0, 2.5, 3.0, 3.5)]
    first = compute_chunk(source, chunk)
    compute_chunk(source, [(30.0, 9.0), (30.0, 9.5)])
    assert compute_chunk(source, chunk) == first
    assert compute_chunk(source, chunk, (False, True, False, True)) == [first[1], first[3]]
    assert first[0].periods == find_limit_cycle(10.0, 2.0, with_hb_error=False).periods
    assert all(r.periods <= 10 for r in first[2:])


def test_a_guess_newton_cannot_use_falls_back_to_the_path_from_rest(plant):
    """A guess whose monodromy has a multiplier at 1 (M = I) starts the finite-difference
    Newton from the guess (the transient skipped) and reaches the same cycle, as a far state
    does; a state the FMU fails on: the warm attempt gives up, the point is shot from rest as
    without a guess, and ``periods`` counts the warm attempt's periods too."""
    cold = _cold(plant, 5.0, 2.0)
    near = _cold(plant, 5.0, 2.5)
    singular = replace(near, monodromy=((1.0, 0.0), (0.0, 1.0)))
    slow = find_limit_cycle(5.0, 2.0, plant=plant, with_hb_error=False, guess=singular)
    assert slow.converged and slow.periods < cold.periods
    assert slow.u0 == pytest.approx(cold.u0, rel=1e-9)
    assert slow.initial_state == pytest.approx(cold.initial_state, rel=1e-9)
    # Far from the cycle (Newton with the FMU's monodromy reaches it from there too)
    far = replace(near, initial_state=(40.0, -40.0))
    reached = find_limit_cycle(5.0, 2.0, plant=plant, with_hb_error=False, guess=far)
    assert reached.converged and reached.u0 == pytest.approx(cold.u0, rel=1e-9)
    # A state the FMU fails on: the warm attempt's one period, then the path from rest
    failing = replace(near, initial_state=(1e300, 1e300))
    fallen = find_limit_cycle(5.0, 2.0, plant=plant, with_hb_error=False, guess=failing)
    assert (fallen.u0, fallen.vnet_signed, fallen.initial_state) == (cold.u0, cold.vnet_signed,
                                                                      cold.initial_state)
    assert fallen.periods == cold.periods + 1
    # A not-converged or rest-point guess is no guess at all.
    rest = _cold(plant, 0.0, 2.0)
    assert find_limit_cycle(5.0, 2.0, plant=plant, with_hb_error=False, guess=rest).periods == cold.periods


def test_tasks_are_the_grids_warm_blocks_from_their_first_point():
    """One task per warm block holding missing points: 32 consecutive points of the
    serpentine order (every other amplitude row reversed: each point's predecessor is its
    grid neighbour), from the block's first point to its last missing one; only the missing
    ones kept."""
    grid = SweepGrid(tuple(float(a) for a in range(1, 5)), tuple(0.5 + 0.5 * k for k in range(20)))
    assert grid.size == 80 and WARM_BLOCK == 32
    tasks = list(warm_tasks(grid, [3, 39, 40, 70]))   # serpentine positions 3, 20, 40, 69
    assert [len(t.points) for t in tasks] == [21, 9, 6]
    assert [t.count for t in tasks] == [2, 1, 1]
    assert tasks[0].points[19:21] == ((1.0, 10.0), (2.0, 10.0))  # the row turns along A
    assert tasks[0].keep[3] and tasks[0].keep[20] and sum(tasks[0].keep) == 2
    assert tasks[1].points[0] == (2.0, 4.0) and tasks[1].points[-1] == (3.0, 0.5)
    everything = [p for t in warm_tasks(grid, range(80)) for p in t.points]
    assert sorted(everything) == sorted(grid.points)
    for before, after in zip(everything, everything[1:]):   # neighbours all the way
        assert (before[0] == after[0] and abs(before[1] - after[1]) == 0.5) or \
            (before[1] == after[1] and abs(before[0] - after[0]) == 1.0)


def test_a_pool_takes_the_same_tasks_last_to_first():
    """reverse=True (the local pool's order: the cheap small-amplitude blocks last) yields
    the very tasks of the grid order, last to first."""
    grid = SweepGrid(tuple(float(a) for a in range(1, 5)), tuple(0.5 + 0.5 * k for k in range(20)))
    for missing in ([3, 39, 40, 70], range(80), [79]):
        forward = list(warm_tasks(grid, missing))
        assert list(warm_tasks(grid, missing, reverse=True)) == forward[::-1]


def test_the_guess_is_the_nearest_cycle_on_the_nearer_line_ties_to_the_earlier():
    """Neighbours' one-pass search against a brute force over every remembered cycle: the
    line whose nearest cycle is relatively closer, its nearest and next nearest cycles (the
    earlier-added first among equal distances), as a stable sort would give them."""

    base = find_limit_cycle(5.0, 2.0, with_hb_error=False)
    rng = np.random.default_rng(3)
    amplitudes, omegas = (1.0, 2.0, 3.0, 4.0, 5.0), (0.5, 1.0, 1.5, 2.0, 2.5)
    for _ in range(40):
        cycles = [replace(base, amplitude=float(rng.choice(amplitudes)),
                          forcing_frequency=float(rng.choice(omegas)),
                          initial_state=(float(rng.uniform(0.1, 1.0)), float(rng.uniform(-1, 1))))
                  for _ in range(int(rng.integers(1, 20)))]
        neighbours = Neighbours()
        for cycle in cycles:
            neighbours.add(cycle)
        a, w = float(rng.choice(amplitudes)), float(rng.choice(omegas))
        best = None
        for same, value, of in ((lambda c: c.amplitude == a, w, lambda c: c.forcing_frequency),
                                (lambda c: c.forcing_frequency == w, a, lambda c: c.amplitude)):
            line = sorted((c for c in cycles if same(c)), key=lambda c: abs(of(c) - value))
            if line:
                distance = abs(of(line[0]) - value) / max(abs(value), abs(of(line[0])), 1e-300)
                if best is None or distance < best[0]:
                    best = (distance, line[0], line[1] if len(line) > 1 else None)
        expected = None if best is None else extrapolated_guess(best[1], best[2], a, w)
        assert neighbours.guess(a, w) == expected
