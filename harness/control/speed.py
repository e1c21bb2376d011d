"""A once-per-period speed loop on the feedforward amplitude (beyond the paper's Section 5).

SI units: time [s], speed [m/s], torque [N m]; ``gain`` [N m/(m/s)].

    tau = A_k sin(Omega t),   |A_{k+1}| = max(0, |A_k| + gain (vnet - v_k))   at t = (k+1) T

where ``v_k = |(x, y)(t) - (x, y)(t - T)| / T`` is the net speed (12) measured over the
period just ended (the first update at ``t = start`` or the first period boundary after it).
The amplitude changes only at ``t = kT``, where ``sin(Omega t) = 0``, so the torque stays
continuous; the communication grid should have a point at every ``kT`` (the scenario runner
inserts them).  The sign of ``A`` is kept.
"""
from __future__ import annotations

import math
from typing import Mapping

from ..errors import ControllerError
from .base import TorqueCommand
from .feedforward import SinusoidalFeedforward

__all__ = ["SpeedLoopFeedforward"]

#: A communication point within this relative distance of kT counts as the boundary.
BOUNDARY_TOLERANCE = 1e-9


class SpeedLoopFeedforward:
    """The feedforward sinusoid with its amplitude corrected once per period (a Controller)."""

    def __init__(self, amplitude: float, forcing_frequency: float, target_vnet: float,
                 gain: float, start: float = 0.0) -> None:
        for name, value in (("amplitude", amplitude), ("target_vnet", target_vnet),
                            ("gain", gain), ("start", start)):
            if not math.isfinite(value):
                raise ControllerError(f"{name} must be finite, got {value!r}")
        if gain < 0.0 or target_vnet <= 0.0:
            raise ControllerError("gain must be >= 0 and target_vnet > 0")
        self.initial_amplitude = float(amplitude)
        self.sign = -1.0 if amplitude < 0.0 else 1.0
        self.forcing_frequency = float(forcing_frequency)
        self.period = 2.0 * math.pi / self.forcing_frequency
        self.target_vnet = float(target_vnet)
        self.gain = float(gain)
        self.start = float(start)
        self.reset()

    def reset(self) -> None:
        self.sinusoid = SinusoidalFeedforward(self.initial_amplitude, self.forcing_frequency)
        self._next_boundary = self.period
        self._previous = (0.0, 0.0, 0.0)   # (t, x, y) at the last boundary: rest at the origin
        self.measured = math.nan

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        if t >= self._next_boundary * (1.0 - BOUNDARY_TOLERANCE):
            t0, x0, y0 = self._previous
            self.measured = math.hypot(outputs["x"] - x0, outputs["y"] - y0) / (t - t0)
            if t >= self.start * (1.0 - BOUNDARY_TOLERANCE):
                magnitude = abs(self.sinusoid.amplitude) + self.gain * (self.target_vnet - self.measured)
                self.sinusoid.amplitude = self.sign * max(0.0, magnitude)
            self._previous = (t, outputs["x"], outputs["y"])
            while self._next_boundary <= t * (1.0 + BOUNDARY_TOLERANCE):
                self._next_boundary += self.period
        return self.sinusoid.command(t, outputs, step)

    def observations(self) -> dict[str, float]:
        """``feedforward_torque`` [N m], ``amplitude`` (current A) [N m] and
        ``vnet_measured`` [m/s] (the last period's, NaN before the first boundary)."""
        return {"feedforward_torque": self.sinusoid.observations()["feedforward_torque"],
                "amplitude": self.sinusoid.amplitude, "vnet_measured": self.measured}
