"""Turn metrics: the hand-written cubic Hermite evaluation (which keeps scipy off the turn's
import path) against scipy's CubicHermiteSpline, and exact on cubics."""
from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from harness.simulation.metrics import hermite_value


def test_hermite_value_matches_scipy():
    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(0.01, 0.1, 300))
    y, m = rng.normal(size=300), rng.normal(size=300)
    spline = CubicHermiteSpline(t, y, m)
    at = np.concatenate([rng.uniform(t[0], t[-1], 2000), t])
    worst = max(abs(hermite_value(t, y, m, a) - float(spline(a))) for a in at)
    assert worst <= 1e-13


def test_hermite_value_is_exact_for_a_cubic():
    t = np.array([0.0, 0.3, 1.0, 2.5])
    def f(s): return 2.0 - s + 0.5 * s**2 - 0.25 * s**3
    def df(s): return -1.0 + s - 0.75 * s**2
    for a in (0.0, 0.1, 0.77, 2.5):
        assert abs(hermite_value(t, f(t), df(t), a) - f(a)) <= 1e-14
