"""Closed paths: the amplitudes where the signed v_net of the exact limit cycle crosses zero
(paper Section 7, Fig. 12), located on the continued branch of limit cycles
(:mod:`harness.analysis.continuation`)."""
from __future__ import annotations

import math
from pathlib import Path

from .. import defaults, validation
from ..analysis.continuation import ContinuationError, continue_limit_cycle
from ..analysis.limit_cycle import find_limit_cycle
from ..errors import SweepError
from ..fmu.plant import Plant, open_plant

__all__ = ["closed_path_amplitudes", "CLOSED_PATH_GRID_STEP", "CLOSED_PATH_MIN_GRID",
           "CLOSED_PATH_XTOL"]

#: The search starts at ``A = max / n``, ``n = max(CLOSED_PATH_MIN_GRID, max / CLOSED_PATH_GRID_STEP)``
#: (the first point of the bracketing grid this search used before the continuation) [N m].
CLOSED_PATH_GRID_STEP = 1.0
CLOSED_PATH_MIN_GRID = 40
#: Root tolerance in A [N m] (inside the continuation's 1e-9).
CLOSED_PATH_XTOL = 1e-11


def closed_path_amplitudes(forcing_frequency: float, max_amplitude: float, *,
                           fmu_path: str | Path | None = None, plant: Plant | None = None,
                           grid_points: int | None = None, xtol: float = CLOSED_PATH_XTOL) -> tuple[float, ...]:
    """Every ``A`` in ``[max_amplitude / n, max_amplitude]`` [N m] where the signed ``v_net``
    crosses zero.

    The branch of limit cycles is continued in ``A`` (pseudo-arclength, from the cycle reached
    from rest at ``A = max / n``; ``n = grid_points``, default one per N m, at least 40) and
    each sign change of the signed ``v_net`` between branch points is refined by Brent's
    method to ``xtol`` in ``A``.  Paper (Section 7): ``A ~ 16.82`` and ``A ~ 175.4`` at
    ``Omega = 1``.  A branch that does not reach ``max_amplitude`` raises SweepError.  An exact
    zero of ``v_net`` counts only where the sign changes across it.
    """
    forcing_frequency = validation.positive(forcing_frequency, "omega", SweepError, " rad/s")
    max_amplitude = validation.positive(max_amplitude, "max_amplitude", SweepError, " N m")
    cap = defaults.MAX_CLOSED_PATH_GRID
    if grid_points is None:
        n = max(CLOSED_PATH_MIN_GRID, math.ceil(max_amplitude / CLOSED_PATH_GRID_STEP))
        if n > cap:
            raise SweepError(f"max_amplitude {max_amplitude!r} N m needs {n:.3g} bracketing points "
                             f"(one per N m), more than the cap {cap}; pass grid_points")
    else:
        n = validation.integer(grid_points, "grid_points", SweepError, 2, cap)
    if plant is None:
        with open_plant(fmu_path) as own:
            return closed_path_amplitudes(forcing_frequency, max_amplitude, plant=own, grid_points=n, xtol=xtol)
    top = find_limit_cycle(max_amplitude, forcing_frequency, plant=plant, with_hb_error=False)
    if top.converged and top.vnet_signed == 0.0 and top.initial_state[0] == 0.0:
        # no forward motion resolved at the largest amplitude (Omega = 1e300, A = 1e-300: the
        # cycle is below the integrator's tolerance), so none at a smaller one: no closed path
        return ()
    start = max_amplitude / n
    try:
        branch = continue_limit_cycle("amplitude", start, max_amplitude, forcing_frequency=forcing_frequency,
                                      plant=plant, xtol=xtol)
    except ContinuationError as exc:
        raise SweepError(str(exc)) from None
    if not branch.reached_stop:
        raise SweepError(f"the branch of limit cycles at Omega = {forcing_frequency!r} stopped at "
                         f"A = {branch.points[-1].parameter!r} before {max_amplitude!r}")
    return tuple(z.parameter for z in branch.vnet_zeros)
