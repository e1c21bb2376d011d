"""Metrics of closed-loop runs: settling time and the net speed (12) over the last period."""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..errors import ScenarioError

__all__ = ["settling_time", "net_speed_last_period"]


def settling_time(time: NDArray[np.float64], signal: NDArray[np.float64], start: float,
                  target: float, band: float) -> float:
    """Time after ``start`` [s] from which |signal - target| <= band for good.

    The crossing into the band is located by linear interpolation between the last
    sample outside it and the next one.  0 if the signal is inside the band from
    ``start`` on; NaN if it is still outside at the last sample.
    """
    after = time >= start
    t, error = time[after], np.abs(signal[after] - target)
    outside = np.flatnonzero(error > band)
    if outside.size == 0:
        return 0.0
    i = int(outside[-1])
    if i == t.size - 1:
        return math.nan
    fraction = (error[i] - band) / (error[i] - error[i + 1])
    return float(t[i] + fraction * (t[i + 1] - t[i]) - start)


def net_speed_last_period(time: NDArray[np.float64], x: NDArray[np.float64],
                          y: NDArray[np.float64], x_rate: NDArray[np.float64],
                          y_rate: NDArray[np.float64], period: float) -> float:
    """Net speed (12) [m/s] over [t_end - T, t_end], x and y Hermite-interpolated at t_end - T."""
    from scipy.interpolate import CubicHermiteSpline

    start = time[-1] - period
    if start < time[0]:
        raise ScenarioError(f"the run ({time[-1] - time[0]:g} s) is shorter than one period")
    x0 = float(CubicHermiteSpline(time, x, x_rate)(start))
    y0 = float(CubicHermiteSpline(time, y, y_rate)(start))
    return math.hypot(x[-1] - x0, y[-1] - y0) / period
