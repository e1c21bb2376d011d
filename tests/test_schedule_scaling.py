"""The communication grid and the reference schedule scale with their sizes, not their
product: the grid merges its breakpoints in one pass, the schedule's lookups are binary
searches.  The grid and the two-point integral are those of the straightforward
implementations (tests/helpers/straightforward_schedules.py) exactly; every integral is
the exact rational one (``fractions.Fraction``) to rounding."""
from __future__ import annotations

import math
import random
import sys
import time
from fractions import Fraction

import numpy as np
import pytest

from harness import defaults
from harness.control.schedule import ReferenceSchedule
from harness.errors import ControllerError
from harness.scenarios.run import prepare
from harness.scenarios.spec import parse_scenario
from harness.simulation.grid import communication_grid
from helpers.straightforward_schedules import insertion_grid, loop_integral

PERIOD = 2.0 * math.pi


def _random_breakpoints(rng: random.Random, duration: float, step: float) -> list[float]:
    points = []
    for _ in range(rng.randint(0, 12)):
        kind = rng.random()
        if kind < 0.3:
            points.append(rng.uniform(-1.0, duration + 1.0))
        elif kind < 0.6:   # within a few merge fractions of a grid point
            points.append(rng.randint(0, int(duration / step) + 1) * step
                          + rng.choice((-1.0, 1.0)) * rng.uniform(0.0, 2e-3 * step))
        elif kind < 0.8 and points:   # near the previous one (a later one replaces it)
            points.append(points[-1] + rng.uniform(-2e-3 * step, 2e-3 * step))
        else:   # exactly a grid point
            points.append(rng.randint(0, int(duration / step)) * step)
    return sorted(points)


def test_grid_is_the_insertion_grid_exactly():
    rng = random.Random(7)
    for _ in range(2000):
        step = rng.choice((0.05, 0.1, 0.013, 1.0 / 3.0))
        duration = rng.uniform(1.0, 20.0)
        breakpoints = _random_breakpoints(rng, duration, step)
        expected = insertion_grid(duration, step, breakpoints)
        got = communication_grid(duration, step, breakpoints)
        assert got.shape == expected.shape and np.array_equal(got, expected), (
            duration, step, breakpoints)
    # the speed loop's boundaries and a reference step with its echo, as the runner gives them
    boundaries = sorted([k * PERIOD for k in range(1, 48)] + [150.0, 150.0 + PERIOD])
    assert np.array_equal(communication_grid(300.0, 0.05, boundaries),
                          insertion_grid(300.0, 0.05, boundaries))


def _seconds(function, *args) -> float:
    best = math.inf
    for _ in range(2):
        started = time.perf_counter()
        function(*args)
        best = min(best, time.perf_counter() - started)
    return best


def test_grid_time_is_linear_in_steps_and_breakpoints():
    # 200 000 steps and 20 000 breakpoints: the insertion grid searches and inserts into a
    # list of 200 000 points for each breakpoint (minutes); one pass is a few times the
    # cost of building the base grid alone, measured here on the same machine.
    duration, step = 10_000.0, 0.05
    breakpoints = sorted(k * 0.4999 + 0.013 for k in range(1, 20_001))
    baseline = _seconds(lambda: np.asarray((np.arange(200_001, dtype=float) * step).tolist()))
    merged = _seconds(communication_grid, duration, step, breakpoints)
    assert merged < 10.0 * baseline + 0.2, (merged, baseline)
    grid = communication_grid(duration, step, breakpoints)
    assert np.all(np.isin(breakpoints, grid)) and np.all(np.diff(grid) > 0.0)
    assert 200_001 < grid.size <= 220_001


def _random_schedule(rng: random.Random, count: int) -> tuple[list[float], list[float]]:
    times = sorted({round(rng.uniform(0.0, 50.0), rng.choice((1, 6, 15))) for _ in range(count)})
    values = [rng.uniform(-3.0, 3.0) for _ in times]
    if rng.random() < 0.3:
        values[0] = 0.0
    return times, values


def _window(rng: random.Random, times: list[float]) -> tuple[float, float]:
    start = rng.choice((rng.uniform(-10.0, 60.0), rng.choice(times)))
    length = rng.choice((PERIOD, rng.uniform(0.0, 30.0), times[-1] - start))
    return start, start + abs(length)


def test_two_point_integral_is_the_former_loop_bit_for_bit():
    rng = random.Random(11)
    for _ in range(5000):
        times, values = _random_schedule(rng, 2)
        schedule = ReferenceSchedule(list(zip(times, values)))
        start, end = _window(rng, times)
        assert schedule.integral(start, end) == loop_integral(times, values, start, end)


def test_integral_is_the_exact_rational_integral_to_rounding():
    rng = random.Random(12)
    for _ in range(600):
        times, values = _random_schedule(rng, rng.choice((1, 3, 5, 20, 60)))
        schedule = ReferenceSchedule(list(zip(times, values)))
        start, end = _window(rng, times)
        got = schedule.integral(start, end)
        exact = _exact_integral(times, values, start, end)
        scale = max(abs(v) for v in values) * (abs(end) + abs(start) + 1.0)
        assert abs(got - float(exact)) <= 1e-13 * scale, (times, values, start, end)


def _exact_integral(times, values, start, end) -> Fraction:
    edges = [Fraction(start)] + [Fraction(t) for t in times if start < t < end] + [Fraction(end)]
    total = Fraction(0)
    for a, b in zip(edges, edges[1:]):
        index = max(sum(1 for t in times if Fraction(t) <= a) - 1, 0)
        total += Fraction(values[index]) * (b - a)
    return total


def _lines_run(function, *args) -> int:
    """Python lines executed in harness/control/schedule.py by ``function(*args)``."""
    count = 0

    def tracer(frame, event, arg):
        nonlocal count
        if frame.f_code.co_filename.endswith("schedule.py"):
            if event == "line":
                count += 1
            return tracer
        return None

    sys.settrace(tracer)
    try:
        function(*args)
    finally:
        sys.settrace(None)
    return count


def test_integral_work_does_not_grow_with_the_schedule():
    small = ReferenceSchedule([(float(k), float(k % 7)) for k in range(10)])
    large = ReferenceSchedule([(k * 0.03, float(k % 7)) for k in range(defaults.MAX_SCHEDULE_POINTS)])
    # a window holding 200 steps of the large schedule, at its middle
    assert _lines_run(large.integral, 150.0, 150.0 + 6.0) == _lines_run(small.integral, 3.5, 8.5)
    # and the former loop visits every entry
    started = time.perf_counter()
    for k in range(2000):
        large.integral(k * 0.1, k * 0.1 + PERIOD)
    assert time.perf_counter() - started < 1.0


def test_schedule_longer_than_the_cap_is_refused():
    points = [(float(k), 0.0) for k in range(defaults.MAX_SCHEDULE_POINTS + 1)]
    with pytest.raises(ControllerError, match="longer than the cap 10000"):
        ReferenceSchedule(points)


def test_speed_loop_grid_of_100k_steps_is_built_in_linear_time(tmp_path):
    # 5000 s at 0.05 s with the speed loop: a breakpoint at every one of the 795 period
    # boundaries of a 100 000-step grid (about 50 s with the insertion grid).
    document = {"scenario": {"name": "long", "duration": 5000.0, "step": 0.05},
                "forcing": {"omega": 1.0, "vnet": 0.2, "speed_gain": 1.0},
                "heading": {"law": "integral", "reference": [[0.0, 0.0], [150.0, 1.0]]}}
    scenario = parse_scenario(document, tmp_path / "long.toml")
    started = time.perf_counter()
    setup = prepare(scenario)
    elapsed = time.perf_counter() - started
    boundaries = [k * scenario.period for k in range(1, 796)]
    assert np.all(np.isin(boundaries, setup.grid)) and 150.0 + scenario.period in setup.grid
    assert elapsed < 5.0, elapsed
