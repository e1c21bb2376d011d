"""A random torque disturbance: Gaussian, drawn at each communication point, held over the step.

``tau_noise ~ N(0, std^2)`` [N m] from ``numpy.random.default_rng(seed)`` (PCG64, so a seed
gives the same sequence on every platform and numpy version that keeps the generator);
:meth:`TorqueNoise.reset` re-seeds, so every run of a scenario sees the same disturbance.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from ..errors import ControllerError
from .base import TorqueCommand

__all__ = ["TorqueNoise"]


class TorqueNoise:
    """Zero-order-hold Gaussian torque noise of standard deviation ``std`` [N m] (a Controller)."""

    def __init__(self, std: float, seed: int = 0) -> None:
        if not (math.isfinite(std) and std >= 0.0):
            raise ControllerError(f"torque_noise must be a finite number >= 0 N m, got {std!r}")
        self.std = float(std)
        self.seed = int(seed)
        self.reset()

    def reset(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self._last = 0.0

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        self._last = self.std * float(self._rng.standard_normal())
        return TorqueCommand(self._last)

    def observations(self) -> dict[str, float]:
        """``noise_torque`` [N m]."""
        return {"noise_torque": self._last}
