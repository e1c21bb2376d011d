"""Straightforward (quadratic) implementations of the communication grid and of the
reference schedule's integral, to compare the harness's O(log m) ones with, exactly.

``insertion_grid`` is the harness's former ``communication_grid``: the base grid
``k h`` with each breakpoint inserted into (or moved onto) the list one at a time, an
O(steps) search and insertion per breakpoint.  ``loop_integral`` is the former
``ReferenceSchedule.integral``: every entry visited at every call.  The present integral is
checked against the exact rational integral (``fractions.Fraction``) instead of a copy of
its formula.  The merge
tolerances are copied, not imported, so a change to the harness's shows here.
"""
from __future__ import annotations

import math

import numpy as np

GRID_MERGE_TOLERANCE = 1e-9
GRID_MERGE_FRACTION = 1e-3


class Counted(float):
    """A float that counts its comparisons (``Counted.comparisons``), to measure the work
    a search does."""

    comparisons = 0

    def _count(self, other, op):
        Counted.comparisons += 1
        return op(float(self), float(other))

    def __lt__(self, other):
        return self._count(other, float.__lt__)

    def __le__(self, other):
        return self._count(other, float.__le__)

    def __gt__(self, other):
        return self._count(other, float.__gt__)

    def __ge__(self, other):
        return self._count(other, float.__ge__)


def insertion_grid(duration: float, step: float, breakpoints=()) -> np.ndarray:
    steps = duration / step
    count = int(math.floor(steps * (1.0 + 1e-12)))
    grid = [k * step for k in range(count + 1)]
    if duration - grid[-1] > GRID_MERGE_TOLERANCE * max(1.0, duration):
        grid.append(duration)
    else:
        grid[-1] = duration
    for point in breakpoints:
        if not 0.0 < point < duration:
            continue
        index = int(np.searchsorted(grid, point))
        scale = GRID_MERGE_FRACTION * step
        if index < len(grid) and abs(grid[index] - point) <= scale:
            grid[index] = point
        elif index > 0 and abs(grid[index - 1] - point) <= scale:
            grid[index - 1] = point
        else:
            grid.insert(index, point)
    return np.asarray(grid, dtype=float)


def loop_integral(times, values, start: float, end: float) -> float:
    total = values[0] * (end - start)
    for i in range(1, len(times)):
        total += (values[i] - values[i - 1]) * max(0.0, end - max(start, times[i]))
    return total
