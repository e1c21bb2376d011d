"""A closed-form map with a fold and a period doubling, for the continuation's detectors.

``P(x; p) = (x1 + p - x1**2, x2 / 2)``: fixed points ``x1 = +-sqrt(p)``, ``x2 = 0``, with
the multipliers ``1 - 2 x1`` and ``1/2``.  Along the branch from ``p = 2`` downwards:
a period doubling at ``p = 1`` (``x1 = 1``, multiplier -1), a fold at ``p = 0``
(``x1 = 0``, multiplier +1), then the lower half ``x1 = -sqrt(p)``.  Its "signed v_net" is
``x1 - 1/2``: zero at ``p = 1/4`` on the upper half.  The sleigh's own branches have neither
a fold nor a period doubling in the physical range, so this is where the detectors are shown.
"""
from __future__ import annotations

import math

import numpy as np

from harness.analysis.limit_cycle import LimitCycle


class FoldMap:
    """The problem interface of ``harness.analysis.continuation.continue_fixed_points``."""

    parameter = "amplitude"
    tol = 1e-12

    def __init__(self) -> None:
        self.periods = 0

    def valid(self, p: float) -> bool:
        return math.isfinite(p)

    def derivatives(self, x, p: float, central: bool):
        self.periods += 1
        image = np.array([x[0] + p - x[0] ** 2, 0.5 * x[1]])
        return image, np.array([[1.0 - 2.0 * x[0], 0.0], [0.0, 0.5]]), np.array([1.0, 0.0])

    def parameter_derivative(self, x, p: float):
        return np.array([1.0, 0.0])

    def cycle(self, p: float, guess) -> LimitCycle:
        x1 = float(guess[0])
        for _ in range(60):
            if p < 0.0 or x1 == 0.0:
                break
            step = (x1 * x1 - p) / (2.0 * x1)
            x1 -= step
            if abs(step) <= 1e-15 * max(1.0, abs(x1)):
                break
        converged = p >= 0.0 and abs(x1 * x1 - p) <= self.tol * max(1.0, p)
        mu = sorted([complex(1.0 - 2.0 * x1), complex(0.5)], key=lambda z: -abs(z))
        return LimitCycle(amplitude=p, forcing_frequency=1.0, u0=x1, C_u=0.0, C_w=0.0,
                          vnet=abs(x1 - 0.5), vnet_signed=x1 - 0.5, mean_heading=0.0, periods=1,
                          converged=converged, multipliers=tuple(mu),
                          max_multiplier=max(abs(z) for z in mu), residual=abs(x1 * x1 - p),
                          initial_state=(x1, 0.0), hb_error=None,
                          monodromy=((1.0 - 2.0 * x1, 0.0), (0.0, 0.5)))

    def first(self, p: float) -> LimitCycle:
        return self.cycle(p, (math.sqrt(p), 0.0))
