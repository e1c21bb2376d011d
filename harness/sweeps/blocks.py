"""The grid's warm blocks: the order a sweep solves its points in, and their warm starts.

A sweep's task is one block of ``WARM_BLOCK`` consecutive points of the grid's serpentine
order (amplitude-major rows, every other one reversed), so that each point but a block's
first has a grid neighbour solved before it; :class:`Neighbours` turns the cycles solved
before into the guess of the next point (Newton from the neighbour's fixed point, see
:func:`harness.analysis.limit_cycle.find_limit_cycle`'s ``guess``).  A row depends only on
its block, never on the workers or on what a resumed sweep already had.
"""
from __future__ import annotations

import collections
from dataclasses import dataclass
from typing import Iterator, Sequence

import numpy as np

from ..analysis.limit_cycle import LimitCycle, extrapolated_guess

__all__ = ["Neighbours", "WarmTask", "warm_tasks", "warm_block_count", "WARM_BLOCK"]

#: Consecutive points (in the grid's serpentine order) of one warm block: its first point is
#: shot from rest, each next one warm-started from the block's points before it; one task each.
WARM_BLOCK = 32
#: Converged cycles a task remembers as warm starts for its next points (all of its block).
NEIGHBOUR_MEMORY = WARM_BLOCK

class Neighbours:
    """The converged cycles a worker solved last, as warm starts for the next points.

    A point's guess comes from the remembered cycles on its grid line (the same ``A`` or the
    same ``Omega``): the nearest one, linearly extrapolated with the next nearest on that
    line (:func:`~harness.analysis.limit_cycle.extrapolated_guess`); the line whose nearest
    cycle is closer (relative to the parameter) wins.  No cycle on either line: no guess
    (the path from rest).  The guesses depend only on the points solved before in the same
    stream (a chunk, or a serial sweep), so a sweep's rows do not depend on scheduling.
    """

    def __init__(self, memory: int = NEIGHBOUR_MEMORY) -> None:
        self._cycles: collections.deque[LimitCycle] = collections.deque(maxlen=memory)

    def add(self, cycle: LimitCycle) -> None:
        if cycle.converged and cycle.initial_state != (0.0, 0.0):
            self._cycles.append(cycle)

    def guess(self, amplitude: float, forcing_frequency: float) -> LimitCycle | None:
        best: tuple[float, LimitCycle, LimitCycle | None] | None = None
        for along_omega in (True, False):
            value = forcing_frequency if along_omega else amplitude
            # The nearest and next nearest cycle on the line, the earlier one first among
            # equals (a stable sort's first two, in one pass).
            first = second = None
            first_gap = second_gap = 0.0
            for cycle in self._cycles:
                if along_omega:
                    if cycle.amplitude != amplitude:
                        continue
                    gap = abs(cycle.forcing_frequency - value)
                else:
                    if cycle.forcing_frequency != forcing_frequency:
                        continue
                    gap = abs(cycle.amplitude - value)
                if first is None or gap < first_gap:
                    first, first_gap, second, second_gap = cycle, gap, first, first_gap
                elif second is None or gap < second_gap:
                    second, second_gap = cycle, gap
            if first is None:
                continue
            at = first.forcing_frequency if along_omega else first.amplitude
            distance = abs(at - value) / max(abs(value), abs(at), 1e-300)
            if best is None or distance < best[0]:
                best = (distance, first, second)
        if best is None:
            return None
        return extrapolated_guess(best[1], best[2], amplitude, forcing_frequency)


@dataclass(frozen=True)
class WarmTask:
    """One task of a sweep: the points of one warm block of the grid (``WARM_BLOCK``
    consecutive points of its serpentine order), from the block's first point to its last
    point still to compute, solved in that order, each warm-started from the ones before
    it (:class:`Neighbours`); ``keep`` marks the points whose rows are wanted (the others
    are only the warm chain of a resumed sweep's block)."""

    points: tuple[tuple[float, float], ...]
    keep: tuple[bool, ...]

    @property
    def count(self) -> int:
        return sum(self.keep)


def _serpentine(grid, indices) -> np.ndarray:
    """The positions of grid indices ``indices`` in the serpentine order: the amplitude-major
    rows, every other one reversed, so that consecutive points are neighbours on the grid
    (along Omega, and along A where a row turns).  Its own inverse."""
    width = len(grid.omegas)
    row, column = np.divmod(np.asarray(indices, dtype=np.int64), width)
    return row * width + np.where(row % 2 == 0, column, width - 1 - column)


def warm_block_count(grid, indices: Sequence[int]) -> int:
    """The number of tasks :func:`warm_tasks` makes of ``indices``."""
    return int(np.unique(_serpentine(grid, indices) // WARM_BLOCK).size)


def warm_tasks(grid, indices: Sequence[int], reverse: bool = False) -> Iterator[WarmTask]:
    """The tasks of the grid indices ``indices``, one per warm block holding any, made one
    at a time: the blocks are ``WARM_BLOCK`` consecutive positions of the serpentine order
    (:func:`_serpentine`), so each point of a block but the first has its grid neighbour
    before it.

    A row depends only on its block's points before it, never on the workers, the task
    order or which rows a resumed sweep already had: a resumed sweep's rows are byte for
    byte those of a clean one (the block's earlier points are solved again, not written).

    ``reverse``: the blocks last to first (the same tasks): a pool's last tasks are then the
    grid's first blocks, its small amplitudes, the cheapest (a Fig. 9 block at A = 40 costs
    about twice one at A = 1), so the workers end closer together.
    """
    positions = np.sort(_serpentine(grid, indices))
    blocks = positions // WARM_BLOCK
    starts = np.flatnonzero(np.diff(blocks, prepend=-1)) if positions.size else np.zeros(0, int)
    order = range(starts.size - 1, -1, -1) if reverse else range(starts.size)
    for k in order:
        start = starts[k]
        stop = int(starts[k + 1]) if k + 1 < starts.size else positions.size
        wanted = positions[start:stop]
        first, last = int(blocks[start]) * WARM_BLOCK, int(wanted[-1])
        span = np.arange(first, last + 1)
        keep = np.isin(span, wanted)
        yield WarmTask(points=tuple(grid.point(int(i)) for i in _serpentine(grid, span)),
                       keep=tuple(bool(v) for v in keep))
