"""The sinusoidal feedforward torque ``A sin(Omega t + phase)`` as a controller (paper (26)).

``A`` comes from the harmonic-balance feedforward of Section 5
(:func:`harness.analysis.solve_feedforward`).  The derivatives handed to the plant are those
of the quadratic through the torque at ``t, t + h/2, t + h``
(:func:`sample_interpolating_derivatives`), which beat the exact Taylor derivatives for a
signal known ahead.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping

from .. import defaults
from .base import TorqueCommand

__all__ = ["SinusoidalFeedforward", "sample_interpolating_derivatives"]


def sample_interpolating_derivatives(torque: Callable[[float], float], t: float,
                                     step: float) -> tuple[float, float, float]:
    """Value, first and second derivative at t of the quadratic through
    torque(t), torque(t + h/2), torque(t + h).

    For a signal known ahead (the feedforward sinusoid) this beats the exact
    Taylor derivatives: the quadratic's error integrates to O(h^5) over the
    step, the Taylor polynomial's to O(h^4).

    Examples:
        A quadratic torque is reproduced exactly (value, rate, acceleration):

        >>> sample_interpolating_derivatives(lambda t: t * t, 1.0, 0.5)
        (1.0, 2.0, 2.0)
    """
    f0 = torque(t)
    f1 = torque(t + 0.5 * step)
    f2 = torque(t + step)
    return f0, (-3.0 * f0 + 4.0 * f1 - f2) / step, 4.0 * (f0 - 2.0 * f1 + f2) / step**2


class SinusoidalFeedforward:
    """``tau = amplitude sin(forcing_frequency t + phase)`` [N m], open loop.

    Attributes: amplitude ``A`` [N m]; forcing_frequency ``Omega`` [rad/s]; phase [rad].
    """

    def __init__(self, amplitude: float, forcing_frequency: float = defaults.FORCING_FREQUENCY,
                 phase: float = 0.0) -> None:
        self.amplitude = float(amplitude)
        self.forcing_frequency = float(forcing_frequency)
        self.phase = float(phase)
        self._last = 0.0

    def torque(self, t: float) -> float:
        """The torque at ``t`` [s], N m."""
        return self.amplitude * math.sin(self.forcing_frequency * t + self.phase)

    def reset(self) -> None:
        self._last = 0.0

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        if step > 0.0:
            value, rate, accel = sample_interpolating_derivatives(self.torque, t, step)
        else:
            value, rate, accel = self.torque(t), 0.0, 0.0
        self._last = value
        return TorqueCommand(value, rate, accel)

    def observations(self) -> dict[str, float]:
        """``feedforward_torque`` [N m] of the last command."""
        return {"feedforward_torque": self._last}
