"""Communication grids: the points at which a closed loop exchanges values with the FMU."""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..errors import ScenarioError as _CapError

__all__ = ["communication_grid", "GRID_MERGE_TOLERANCE", "GRID_MERGE_FRACTION"]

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
    point instead (no sliver steps).
    """
    steps = duration / step
    if not steps <= defaults.MAX_LOOP_STEPS:
        raise _CapError(f"duration {duration!r} s / step {step!r} s is {steps:.3g} steps, more "
                            f"than the cap {defaults.MAX_LOOP_STEPS}")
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


