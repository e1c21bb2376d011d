"""Communication grids: the points at which a closed loop exchanges values with the FMU."""
from __future__ import annotations

import bisect
import math
from typing import Iterable

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..errors import ScenarioError as _CapError

__all__ = ["communication_grid", "turn_grid", "GRID_MERGE_TOLERANCE", "GRID_MERGE_FRACTION"]

#: Relative distance under which the end time replaces the last grid point.
GRID_MERGE_TOLERANCE = 1e-9
#: A breakpoint closer than this fraction of the step to a grid point replaces that point.
GRID_MERGE_FRACTION = 1e-3


class ScenarioError(ValueError):
    """Invalid scenario input (bad number, inconsistent times); one line for the CLI."""


def communication_grid(duration: float, step: float,
                       breakpoints: Iterable[float] = ()) -> NDArray[np.float64]:
    """Communication points ``0, h, 2h, ..., duration`` [s] plus ``breakpoints`` in between.

    Grid times are computed as ``k * h`` (no accumulated round-off); the last step is
    shortened to end exactly at ``duration``.  Breakpoints (instants where an input has a
    kink, e.g. the heading reference's jump) are inserted so that no step straddles
    them; one closer than ``GRID_MERGE_FRACTION * step`` to a grid point replaces that
    point instead (no sliver steps), a later one replacing an earlier one the same way.

    The breakpoints are taken in increasing order and merged with the base grid in one
    pass (a binary search per breakpoint): O(steps + breakpoints log steps).

    Examples:
        >>> from harness import communication_grid
        >>> communication_grid(1.0, 0.25).tolist()
        [0.0, 0.25, 0.5, 0.75, 1.0]
        >>> communication_grid(1.0, 0.25, breakpoints=(0.6,)).tolist()
        [0.0, 0.25, 0.5, 0.6, 0.75, 1.0]
        >>> communication_grid(1.0, 0.3).tolist()  # the last step ends at the duration
        [0.0, 0.3, 0.6, 0.8999999999999999, 1.0]
    """
    steps = duration / step
    if not steps <= defaults.MAX_LOOP_STEPS:
        raise _CapError(f"duration {duration!r} s / step {step!r} s is {steps:.3g} steps, more "
                            f"than the cap {defaults.MAX_LOOP_STEPS}")
    count = int(math.floor(steps * (1.0 + 1e-12)))
    base = (np.arange(count + 1, dtype=float) * step).tolist()
    if duration - base[-1] > GRID_MERGE_TOLERANCE * max(1.0, duration):
        base.append(duration)
    else:
        base[-1] = duration
    scale = GRID_MERGE_FRACTION * step
    merged: list[float] = []   # the grid below the current breakpoint (final)
    taken = 0                  # base[:taken] are in merged (or were replaced)
    for point in sorted(breakpoints):
        if not 0.0 < point < duration:
            continue
        if merged and merged[-1] == point:
            continue           # already a grid point
        below = bisect.bisect_left(base, point, lo=taken)
        merged.extend(base[taken:below])
        taken = below
        if taken < len(base) and abs(base[taken] - point) <= scale:
            merged.append(point)   # moves the next grid point onto the breakpoint
            taken += 1
        elif merged and abs(merged[-1] - point) <= scale:
            merged[-1] = point     # moves the previous one
        else:
            merged.append(point)
    merged.extend(base[taken:])
    return np.asarray(merged, dtype=float)


def turn_grid(duration: float, step: float, turn_time: float, period: float,
              start_time: float = 0.0) -> NDArray[np.float64]:
    """The turn's grid (Section 6.2), the one every engine and master of the turn runs:
    ``start_time +`` :func:`communication_grid` with the heading reference's two kinks
    inserted, its jump at ``turn_time`` and the window's end ``turn_time + period`` [s]
    (the period-mean heading (25) has a kink there)."""
    return start_time + communication_grid(duration, step,
                                           breakpoints=(turn_time, turn_time + period))
