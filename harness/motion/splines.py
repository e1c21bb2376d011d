"""Cubic interpolating splines in numpy: the C2 cubic through given knots, with not-a-knot,
natural or periodic end conditions, one cubic per interval in the power basis.

The path follower's spline paths and the averaged model's lookups need nothing more, and
importing ``scipy.interpolate`` costs ~1.2 s (it pulls in ``scipy.optimize``,
``scipy.special``, ``scipy.sparse`` and ``scipy.spatial``): more than the rest of a path
scenario's preparation.  The coefficients agree with scipy's ``CubicSpline`` to rounding
(``tests/test_splines.py`` holds them against it); scipy solves the same system in another
order, so the last bits can differ.

The system is the classical one for the second derivatives ``M_i`` at the knots (e.g. de
Boor, *A Practical Guide to Splines*, ch. IV), for intervals ``h_i = x_{i+1} - x_i``::

    h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1}
        = 6 ((y_{i+1} - y_i) / h_i - (y_i - y_{i-1}) / h_{i-1}),

closed by ``M_0 = M_{n-1} = 0`` (natural), a continuous third derivative at the second and
the last-but-one knot (not-a-knot: those two equations eliminate ``M_0`` and ``M_{n-1}``),
or ``M_0 = M_{n-1}`` with the equation wrapped around (periodic; a cyclic system, solved by
Sherman-Morrison).  Every system is tridiagonal, so a spline of ``n`` knots costs O(n).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["PiecewiseCubic", "cubic_spline"]

END_CONDITIONS = ("not-a-knot", "natural", "periodic")


@dataclass(frozen=True, eq=False)
class PiecewiseCubic:
    """A piecewise cubic over the knots ``x`` (increasing, ``n``): on ``[x_k, x_{k+1}]`` the
    value is ``c[0, k] s^3 + c[1, k] s^2 + c[2, k] s + c[3, k]`` with ``s = u - x_k``
    (``c``: shape ``(4, n - 1)`` plus the values' shape, scipy's ``PPoly`` layout).  Beyond
    the ends the end pieces go on."""

    x: NDArray[np.float64]
    c: NDArray[np.float64]

    def __call__(self, u: ArrayLike) -> NDArray[np.float64]:
        """The values at ``u`` (any shape; the result has ``u``'s shape plus the values')."""
        u = np.asarray(u, dtype=float)
        flat = u.ravel()
        k = np.clip(np.searchsorted(self.x, flat, side="right") - 1, 0, self.x.size - 2)
        s = (flat - self.x[k]).reshape((-1,) + (1,) * (self.c.ndim - 2))
        c = self.c[:, k]
        # the order of the sum and of the powers is the lookups' (turning._cubic_in_bias)
        z = s * s
        value = ((c[3] + c[2] * s) + c[1] * z) + c[0] * (z * s)
        return value.reshape(u.shape + self.c.shape[2:])

    def derivative(self) -> PiecewiseCubic:
        """The first derivative (a piecewise quadratic, kept in the same layout)."""
        c = self.c
        return PiecewiseCubic(self.x, np.stack([np.zeros_like(c[0]), 3.0 * c[0], 2.0 * c[1], c[2]]))


def _tridiagonal(lower: NDArray, diagonal: NDArray, upper: NDArray, rhs: NDArray) -> NDArray:
    """Solve the tridiagonal system (``lower[0]`` and ``upper[-1]`` unused) by elimination
    without pivoting: the spline systems are diagonally dominant, or nearly so."""
    n = diagonal.size
    d = diagonal.astype(float).copy()
    r = rhs.astype(float).copy()
    for i in range(1, n):
        w = lower[i] / d[i - 1]
        d[i] -= w * upper[i - 1]
        r[i] -= w * r[i - 1]
    out = np.empty_like(r)
    out[-1] = r[-1] / d[-1]
    for i in range(n - 2, -1, -1):
        out[i] = (r[i] - upper[i] * out[i + 1]) / d[i]
    return out


def cubic_spline(knots: ArrayLike, values: ArrayLike, end: str = "not-a-knot") -> PiecewiseCubic:
    """The C2 cubic interpolating ``values`` (shape ``(n,)`` or ``(n, d)``) at ``knots``
    (``n``, strictly increasing) with the ``end`` condition: ``"not-a-knot"`` (``n >= 4``),
    ``"natural"`` (``n >= 2``) or ``"periodic"`` (``n >= 4``, the last value repeating the
    first).

    Raises:
        ValueError: bad shapes, knots not increasing, too few knots for ``end``, or a
            periodic spline whose ends differ.
    """
    x = np.asarray(knots, dtype=float)
    y = np.asarray(values, dtype=float)
    if end not in END_CONDITIONS:
        raise ValueError(f"end must be one of {', '.join(END_CONDITIONS)}, got {end!r}")
    if x.ndim != 1 or y.ndim not in (1, 2) or y.shape[0] != x.size:
        raise ValueError(f"knots ({x.shape}) and values ({y.shape}) do not match")
    n = x.size
    if n < (2 if end == "natural" else 4):
        raise ValueError(f"a {end} cubic spline needs at least {2 if end == 'natural' else 4} "
                         f"knots, got {n}")
    h = np.diff(x)
    if not np.all(h > 0.0):
        raise ValueError("the knots must increase strictly")
    if end == "periodic" and not np.array_equal(y[0], y[-1]):
        raise ValueError("a periodic spline's last value must repeat its first")
    column = (slice(None),) + (None,) * (y.ndim - 1)
    slope = np.diff(y, axis=0) / h[column]
    moments = np.zeros_like(y)
    if end == "periodic":
        # unknowns M_0 .. M_{n-2} (M_{n-1} = M_0), row i couples i-1, i, i+1 cyclically
        m = n - 1
        before = np.roll(h, 1)                      # h_{i-1}, with h_{-1} = h_{n-2}
        diagonal = 2.0 * (before + h)
        rhs = 6.0 * (slope - np.roll(slope, 1, axis=0))
        # Sherman-Morrison: A = T + w v^T with the corners moved onto T's diagonal
        gamma = -diagonal[0]
        t_diagonal = diagonal.copy()
        t_diagonal[0] -= gamma
        t_diagonal[-1] -= before[0] * h[-1] / gamma
        lower, upper = before, h
        w = np.zeros(m)
        w[0], w[-1] = gamma, h[-1]
        first = _tridiagonal(lower, t_diagonal, upper, rhs)
        second = _tridiagonal(lower, t_diagonal, upper, w)
        v_first = first[0] + before[0] / gamma * first[-1]
        v_second = second[0] + before[0] / gamma * second[-1]
        moments[:-1] = first - np.multiply.outer(second, v_first / (1.0 + v_second))
        moments[-1] = moments[0]
    elif n > 2:
        inner = slice(1, n - 1)
        lower = h[:-1].copy()                          # h_{i-1}, rows i = 1 .. n-2
        diagonal = 2.0 * (h[:-1] + h[1:])
        upper = h[1:].copy()
        rhs = 6.0 * (slope[1:] - slope[:-1])
        if end == "not-a-knot":
            # M_0 = ((h0 + h1) M_1 - h0 M_2) / h1, and its mirror at the other end
            diagonal[0] += h[0] * (h[0] + h[1]) / h[1]
            upper[0] -= h[0] * h[0] / h[1]
            diagonal[-1] += h[-1] * (h[-1] + h[-2]) / h[-2]
            lower[-1] -= h[-1] * h[-1] / h[-2]
        moments[inner] = _tridiagonal(lower, diagonal, upper, rhs)
        if end == "not-a-knot":
            moments[0] = ((h[0] + h[1]) * moments[1] - h[0] * moments[2]) / h[1]
            moments[-1] = ((h[-1] + h[-2]) * moments[-2] - h[-1] * moments[-3]) / h[-2]
    hh = h[column]
    c = np.empty((4,) + slope.shape)
    c[0] = (moments[1:] - moments[:-1]) / (6.0 * hh)
    c[1] = 0.5 * moments[:-1]
    c[2] = slope - hh * (2.0 * moments[:-1] + moments[1:]) / 6.0
    c[3] = y[:-1]
    return PiecewiseCubic(x, c)
