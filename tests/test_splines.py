"""The numpy cubic splines (harness.motion.splines) against scipy's CubicSpline, the
independent implementation: coefficients and values to rounding for every end condition,
one- and two-dimensional values, uneven knots, and the bad input refused."""
import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from harness.motion.splines import cubic_spline

SCIPY_END = {"not-a-knot": "not-a-knot", "natural": "natural", "periodic": "periodic"}


def _knots(rng, n):
    return np.cumsum(rng.uniform(0.05, 3.0, n)) - 1.0


@pytest.mark.parametrize("end", sorted(SCIPY_END))
@pytest.mark.parametrize("n", [4, 5, 17, 400])
@pytest.mark.parametrize("columns", [0, 2])
def test_the_spline_is_scipys_to_rounding(end, n, columns):
    rng = np.random.default_rng(n * 7 + columns)
    x = _knots(rng, n)
    y = rng.normal(size=(n, columns) if columns else n) * 10.0
    if end == "periodic":
        y[-1] = y[0]
    ours = cubic_spline(x, y, end)
    theirs = CubicSpline(x, y, bc_type=SCIPY_END[end])
    scale = np.max(np.abs(theirs.c), axis=1, keepdims=True)
    assert np.max(np.abs(ours.c - theirs.c) / scale) < 1e-11
    u = np.concatenate([x, rng.uniform(x[0] - 1.0, x[-1] + 1.0, 3000)])   # beyond the ends too
    # beyond the ends the end pieces go on (scipy wraps a periodic spline unless told not to)
    np.testing.assert_allclose(ours(u), theirs(u, 0, True), rtol=0, atol=1e-11 * np.max(np.abs(y)))
    np.testing.assert_allclose(ours.derivative()(u), theirs(u, 1, True), rtol=0,
                               atol=1e-10 * np.max(np.abs(theirs(x, 1))))
    np.testing.assert_array_equal(ours(x[:-1]), y[:-1])   # the knots' values exactly


def test_the_conditions_hold():
    """Independently of scipy: C2 at the inner knots; natural ends have M = 0; periodic ends
    match in the first and second derivatives; not-a-knot has one cubic over the first two
    and the last two intervals (a continuous third derivative there)."""
    rng = np.random.default_rng(11)
    x = _knots(rng, 9)
    y = rng.normal(size=9)
    for end in sorted(SCIPY_END):
        yy = y.copy()
        if end == "periodic":
            yy[-1] = yy[0]
        c = cubic_spline(x, yy, end).c
        h = np.diff(x)
        end_value = ((c[0] * h + c[1]) * h + c[2]) * h + c[3]
        slope_end = (3.0 * c[0] * h + 2.0 * c[1]) * h + c[2]
        second_end = 6.0 * c[0] * h + 2.0 * c[1]
        np.testing.assert_allclose(end_value, yy[1:], atol=1e-12)
        np.testing.assert_allclose(slope_end[:-1], c[2, 1:], atol=1e-11)
        np.testing.assert_allclose(second_end[:-1], 2.0 * c[1, 1:], atol=1e-10)
        if end == "natural":
            assert abs(c[1, 0]) < 1e-14 and abs(second_end[-1]) < 1e-10
        elif end == "periodic":
            assert slope_end[-1] == pytest.approx(c[2, 0], abs=1e-11)
            assert second_end[-1] == pytest.approx(2.0 * c[1, 0], abs=1e-10)
        else:
            assert c[0, 0] == pytest.approx(c[0, 1], abs=1e-10)
            assert c[0, -1] == pytest.approx(c[0, -2], abs=1e-10)


def test_a_spline_of_ten_thousand_knots_is_fast_and_exact_at_the_knots():
    """The cap of a spline path's points: the tridiagonal systems cost O(n)."""
    rng = np.random.default_rng(5)
    x = _knots(rng, 10_000)
    y = np.column_stack([np.sin(x), np.cos(0.3 * x)])
    spline = cubic_spline(x, y, "natural")
    np.testing.assert_allclose(spline(x), y, rtol=0, atol=1e-12)


@pytest.mark.parametrize("args, message", [
    (([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], "not-a-knot"), "at least 4 knots"),
    (([0.0], [1.0], "natural"), "at least 2 knots"),
    (([0.0, 1.0, 1.0, 2.0], [1.0, 2.0, 3.0, 4.0], "natural"), "increase strictly"),
    (([0.0, 1.0, 2.0, 3.0], [1.0, 2.0, 3.0, 4.0], "periodic"), "repeat its first"),
    (([0.0, 1.0, 2.0, 3.0], [1.0, 2.0, 3.0], "natural"), "do not match"),
    (([0.0, 1.0, 2.0, 3.0], [1.0, 2.0, 3.0, 4.0], "clamped"), "end must be one of"),
])
def test_bad_input_is_refused(args, message):
    with pytest.raises(ValueError, match=message):
        cubic_spline(*args)
