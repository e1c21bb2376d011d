"""Closed paths: the amplitudes where the signed v_net of the exact limit cycle crosses zero
(paper Section 7, Fig. 12)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import defaults, validation
from ..analysis.limit_cycle import find_limit_cycle
from ..errors import SweepError
from ..fmu.plant import Plant, open_plant

__all__ = ["closed_path_amplitudes", "CLOSED_PATH_GRID_STEP", "CLOSED_PATH_MIN_GRID",
           "CLOSED_PATH_XTOL"]

#: Closed-path search: amplitude step of the bracketing grid [N m] and root tolerance in A.
CLOSED_PATH_GRID_STEP = 1.0
CLOSED_PATH_MIN_GRID = 40
CLOSED_PATH_XTOL = 1e-7


def _signed_vnet(plant: Plant, amplitude: float, forcing_frequency: float) -> float:
    cycle = find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False)
    if not cycle.converged:
        raise SweepError(f"the limit cycle at A = {amplitude!r}, Omega = {forcing_frequency!r} did not converge")
    return cycle.vnet_signed


def closed_path_amplitudes(forcing_frequency: float, max_amplitude: float, *,
                           fmu_path: str | Path | None = None, plant: Plant | None = None,
                           grid_points: int | None = None, xtol: float = CLOSED_PATH_XTOL) -> tuple[float, ...]:
    """Every ``A`` in ``(0, max_amplitude]`` [N m] where the signed ``v_net`` crosses zero.

    Bracketed on the grid ``A_k = k max / n`` (``n = grid_points``, default one point per
    N m, at least 40) and refined by Brent's method to ``xtol`` in ``A`` (1e-7 by default,
    well inside the required 1e-6).  Paper (Section 7): ``A ~ 16.82`` and ``A ~ 175.4`` at
    ``Omega = 1``.  A grid point whose cycle does not converge raises SweepError.  An
    exact zero of ``v_net`` counts only where the sign changes across it.
    """
    from scipy.optimize import brentq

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
    amplitudes = max_amplitude * np.arange(1, n + 1) / n
    values = [_signed_vnet(plant, float(a), forcing_frequency) for a in amplitudes]
    roots: list[float] = []
    for k in range(len(amplitudes)):
        if values[k] == 0.0:
            # A closed path only where v_net changes sign across this point; an exact zero
            # without one (no motion resolved: Omega = 1e300, A = 1e-300) is not a path.
            if 0 < k < len(amplitudes) - 1 and values[k - 1] * values[k + 1] < 0.0:
                roots.append(float(amplitudes[k]))
        elif k + 1 < len(amplitudes) and values[k] * values[k + 1] < 0.0:
            root = brentq(lambda a: _signed_vnet(plant, a, forcing_frequency), float(amplitudes[k]),
                          float(amplitudes[k + 1]), xtol=xtol, rtol=4 * np.finfo(float).eps)
            roots.append(float(root))
    return tuple(roots)
