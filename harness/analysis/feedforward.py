"""Feedforward speed control: the torque amplitude that yields a prescribed ``v_net``.

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Section 5, equations (16), (20)-(23).
SI units: ``v_net`` and ``u`` [m/s], ``w`` [rad/s], ``A`` [N m], ``Omega`` [rad/s].

The unknowns are the harmonic balance coefficients (see :mod:`harness.harmonic_balance`)
and the amplitude ``A``; the equations are the balance equations ((16a)-(16e) for
``K = 1``) plus (23)::

    v_net = (1/T) int_0^T u(t) cos(theta(t)) dt

with ``theta`` the **zero-mean** antiderivative of ``w`` (average heading ``theta_c = 0``).
This interpretation is the one that reproduces the paper (``A = -1.1403`` for
``v_net = 0.2``, ``Omega = 1``); taking instead ``theta(0) = 0`` gives ``A = -1.1408``,
which does not.  It is also the physically right one: by the half-period symmetry
``u(t + T/2) = u(t)``, ``theta(t + T/2) = -theta(t)`` of the zero-mean heading, the
lateral drift ``<u sin theta>`` vanishes, so (23) is then the full net speed (12) for
any heading offset, whereas ``theta(0) = 0`` rotates the motion and (23) only measures
its projection ``v_net cos(theta_0)``.

The integral is evaluated with the uniform trapezoidal rule over one period
(spectrally accurate for the smooth periodic integrand; 512 points by default) and
its derivative with respect to the unknowns analytically::

    d v/d x_u = <cos(theta) phi_u>,      d v/d x_w = -<u sin(theta) Theta_w>

(``phi_u`` the ``u`` basis, ``Theta_w`` the antiderivative of the ``w`` basis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np
from numpy.typing import NDArray

from .harmonic_balance import (
    GalerkinGrid,
    HarmonicBalanceError,
    HarmonicBalanceSolution,
    evaluate_balance,
    build_grid,
    minimum_grid_points,
    newton_solve,
    quasi_linear_guess,
    solve_harmonic_balance,
)
from .. import defaults, validation
from ..errors import FeedforwardError
from ..parameters import SleighParameters

__all__ = ["FeedforwardError", "FeedforwardSolution", "predicted_vnet", "solve_feedforward"]

#: Default number of trapezoid points per period for the quadrature of (23).
DEFAULT_QUADRATURE_POINTS = 512
#: Accept the direct Newton result only if ``|A|`` is within this factor of the small-amplitude
#: estimate; otherwise the first crossing of (23) is bracketed by a scan (smallest ``|A|``).
ACCEPT_FACTOR = 4.0
#: Geometric growth of the amplitude scan that brackets the first crossing of |(23)| = vnet.
SCAN_GROWTH = 1.05
#: The scan starts at this fraction of the small-amplitude estimate |A_0| (an underestimate
#: of the first crossing: (23) <= u_c).
SCAN_START_FRACTION = 0.1


@dataclass(frozen=True, eq=False)
class FeedforwardSolution(HarmonicBalanceSolution):
    """Limit cycle plus the torque amplitude that gives the requested ``v_net``.

    Inherits all fields/properties of :class:`HarmonicBalanceSolution` (``amplitude`` is
    the solved ``A`` [N m]; ``iterations`` and ``residual`` refer to the joint Newton
    solve of (16) + (23), the residual being the max-abs norm over all equations).

    Attributes:
        vnet: requested net speed [m/s] (a magnitude, (12)).
        vnet_predicted: ``|(23)|`` at the solution [m/s], the magnitude (12) of the HB
            cycle's net velocity (equal to ``vnet`` to the Newton tolerance).
        vnet_signed_predicted: (23) itself [m/s]: negative on the far branch (past the
            first closed path, ``|A| > 15.86`` at ``Omega = 1``), where the sleigh drifts
            backwards along its mean heading.
    """

    vnet: float
    vnet_predicted: float
    vnet_signed_predicted: float = math.nan


def _vnet_and_gradient(
    x: NDArray[np.float64], grid: GalerkinGrid
) -> Tuple[float, NDArray[np.float64]]:
    """(23) by the trapezoid rule on ``grid`` and its analytic gradient in the HB unknowns."""
    nu = grid.n_u
    u = grid.u_basis @ x[:nu]
    theta = grid.theta_basis @ x[nu:]
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    n = grid.n_points
    value = float(np.mean(u * cos_t))
    grad = np.concatenate((grid.u_basis.T @ cos_t / n, -(grid.theta_basis.T @ (u * sin_t)) / n))
    return value, grad


def _validate_points(quadrature_points: object, harmonics: int) -> int:
    return validation.integer(quadrature_points, "quadrature_points", FeedforwardError,
                              minimum_grid_points(harmonics))


def predicted_vnet(
    solution: HarmonicBalanceSolution, quadrature_points: int = DEFAULT_QUADRATURE_POINTS
) -> float:
    """Net speed (23) [m/s] of a limit cycle, ``<u cos(theta)>`` with zero-mean ``theta``."""
    n = _validate_points(quadrature_points, solution.harmonics)
    grid = build_grid(solution.harmonics, solution.forcing_frequency, n)
    return _vnet_and_gradient(solution.coefficients, grid)[0]


def _mirror(y: NDArray[np.float64], n_u: int) -> NDArray[np.float64]:
    """Symmetry ``A -> -A, w -> -w`` (``u`` unchanged) of the joint unknown vector."""
    z = y.copy()
    z[n_u:-1] *= -1.0
    z[-1] *= -1.0
    return z


def solve_feedforward(
    vnet: float,
    forcing_frequency: float,
    harmonics: int = 1,
    params: SleighParameters = SleighParameters(),
    sign: int = -1,
    tol: float = 1e-12,
    max_iterations: int = 50,
    quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
    max_amplitude: float = defaults.FEEDFORWARD_MAX_AMPLITUDE,
) -> FeedforwardSolution:
    """Solve (16) together with ``|(23)| = vnet`` for the smallest ``|A|`` of sign ``sign``.

    Args:
        vnet: requested net speed [m/s], > 0.
        forcing_frequency: forcing frequency ``Omega`` [rad/s], > 0.
        harmonics: number ``K`` of harmonic pairs in the limit-cycle ansatz.
        params: sleigh parameters (``damping > 0`` and ``wheel_offset > 0`` required).
        sign: ``-1`` (paper's choice, ``A < 0``) or ``+1``.  ``A -> -A, w -> -w`` maps one
            branch onto the other (``u`` and ``v_net`` unchanged), so this only fixes the phase.
        tol: Newton tolerance, ``max|R| <= tol * scale`` as in the harmonic balance solver.
        max_iterations: Newton iterations allowed.
        quadrature_points: trapezoid points per period for (23) (>= ``8K + 8``).

        max_amplitude: the searched range is ``0 < |A| <= max_amplitude`` [N m].

    Target and branch: the paper's net speed is the magnitude (12); on the half-period
    symmetric cycle (23) is the signed net velocity along the mean heading, so the target
    is ``|(23)| = vnet``.  (23) is not monotonic in ``|A|`` (paper parameters, ``Omega =
    1``, K = 1: a first maximum of 1.206 m/s at ``|A| = 5.70``, a sign change at ``|A| =
    15.86``, the first closed path of Figs. 11-12; K = 3 changes sign at 16.815), so
    several amplitudes reach the same speed; the one returned is the smallest ``|A|``.  It
    is found by a geometric scan of harmonic-balance solutions (continuation, factor
    ``SCAN_GROWTH``) from ``|A_0|/10`` upward to the first sample where ``|(23)| >= vnet``,
    then Newton on the joint system: from the describing-function guess if its root lies in
    that bracket, else from the interpolated point.  ``A_0`` is the
    describing-function estimate ``u_c (alpha^2 Omega^2 + m^2 b^2 u_c^2) = m b A^2 / (2c)``
    with ``u_c = vnet``.  Both signs of ``A`` give the same speed (``A -> -A, w -> -w``
    leaves ``u`` and (23) unchanged), the paper's Section 5 uses ``A < 0`` (``A =
    -1.1403``), the default.  E.g. ``vnet = 1.5`` (above the first maximum) is reached
    at ``A = -26.4`` on the far branch, not at the ``-189.7`` where the signed (23) is +1.5.

    Raises:
        FeedforwardError: invalid input, no convergence, or ``vnet`` not reached for
            ``|A| <= max_amplitude``.

    Examples:
        The paper's Section 5: the amplitude ``A`` [N m] that drives the sleigh at
        ``v_net = 0.2`` m/s with ``Omega = 1`` rad/s (the paper prints -1.1403).

        >>> from harness import solve_feedforward
        >>> feedforward = solve_feedforward(0.2, 1.0)
        >>> round(feedforward.amplitude, 5)
        -1.14033
        >>> round(feedforward.u_mean, 4), round(feedforward.vnet_predicted, 12)
        (0.2106, 0.2)
    """
    v = validation.positive(vnet, "vnet", FeedforwardError, " m/s")
    frequency = validation.positive(forcing_frequency, "omega", FeedforwardError, " rad/s")
    if isinstance(sign, bool) or sign not in (-1, 1):
        raise FeedforwardError(f"sign must be -1 or +1, got {sign!r}")
    k = validation.integer(harmonics, "harmonics", FeedforwardError)
    if not isinstance(params, SleighParameters):
        raise FeedforwardError(f"params must be SleighParameters, got {type(params).__name__}")
    if params.damping <= 0.0 or params.wheel_offset <= 0.0:
        raise FeedforwardError("params.damping and params.wheel_offset must be > 0 for forward motion")
    tol = validation.positive(tol, "tol", FeedforwardError)
    max_iterations = validation.integer(max_iterations, "max_iterations", FeedforwardError)
    n = _validate_points(quadrature_points, k)
    limit = validation.positive(max_amplitude, "max_amplitude", FeedforwardError, " N m")

    with validation.numerical_failures(FeedforwardError,
                                       f"feedforward solve (vnet={v:g}, Omega={frequency:g}, K={k})"):
        return _solve(v, frequency, k, params, sign, tol, max_iterations, n, limit)


def _solve(v: float, frequency: float, k: int, params: SleighParameters, sign: int, tol: float,
           max_iterations: int, n: int, limit: float) -> FeedforwardSolution:
    """:func:`solve_feedforward` on validated input."""
    grid = build_grid(k, frequency, n)
    n_u = grid.n_u
    m, b, c, alpha = params.mass, params.wheel_offset, params.damping, params.alpha
    a0 = sign * math.sqrt(2.0 * c * v * ((alpha * frequency) ** 2 + (m * b * v) ** 2) / (m * b))
    y1, branch, (low, high) = _bracket_guess(v, a0, frequency, k, params, grid, limit)
    target = branch * v

    def function(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64], float]:
        x, amp = y[:-1], float(y[-1])
        ev = evaluate_balance(x, amp, grid, params)
        assert ev.jacobian is not None
        value, grad = _vnet_and_gradient(x, grid)
        r = np.append(ev.residual, value - target)
        jac = np.zeros((x.size + 1, x.size + 1))
        jac[:-1, :-1] = ev.jacobian
        jac[:-1, -1] = ev.amplitude_derivative
        jac[-1, :-1] = grad
        return r, jac, ev.scale

    # Newton from the describing-function guess first (the classic start, kept so that the
    # paper's case is bit-for-bit as before); its root is taken only if it lies in the scan's
    # bracket of the first crossing, else Newton restarts from the bracket's interpolation.
    y0 = np.append(quasi_linear_guess(a0, frequency, k, params), a0)
    res = newton_solve(function, y0, tol, max_iterations)
    iterations = res.iterations
    if not (res.converged and low <= abs(res.x[-1]) <= high):
        res = newton_solve(function, y1, tol, max_iterations)
        iterations += res.iterations
    if not res.converged:
        raise FeedforwardError(
            f"feedforward solve (vnet={v:g}, Omega={frequency:g}, K={k}) did not converge: {res.message}"
        )
    y = res.x
    if math.copysign(1.0, y[-1]) != sign:
        y = _mirror(y, n_u)
    x, amp = y[:-1], float(y[-1])
    value = _vnet_and_gradient(x, grid)[0]
    base = HarmonicBalanceSolution.from_coefficients(x, amplitude=amp, forcing_frequency=frequency)
    return FeedforwardSolution(
        amplitude=amp,
        forcing_frequency=frequency,
        harmonics=k,
        u_mean=base.u_mean,
        u_harmonics=base.u_harmonics,
        omega_harmonics=base.omega_harmonics,
        iterations=iterations,
        residual=res.residual,
        vnet=v,
        vnet_predicted=abs(value),
        vnet_signed_predicted=value,
    )


def _bracket_guess(
    vnet: float,
    a0: float,
    forcing_frequency: float,
    harmonics: int,
    params: SleighParameters,
    grid: GalerkinGrid,
    limit: float,
) -> Tuple[NDArray[np.float64], int, Tuple[float, float]]:
    """Scan ``|A|`` upward from ``|a0|/10`` to ``limit``; at the first sample with
    ``|(23)| >= vnet`` return the joint guess interpolated on the crossing, the sign of
    (23) there (+1 near branch, -1 far branch) and the bracket ``(|A|_low, |A|_high)``."""
    sign = 1.0 if a0 > 0 else -1.0
    magnitude = min(SCAN_START_FRACTION * abs(a0), limit)
    previous = None
    guess = None
    best = (0.0, 0.0)
    while True:
        amp = sign * magnitude
        try:
            sol = solve_harmonic_balance(amp, forcing_frequency, harmonics, params, initial_guess=guess)
        except HarmonicBalanceError:
            try:
                sol = solve_harmonic_balance(amp, forcing_frequency, harmonics, params)
            except HarmonicBalanceError as exc:
                raise FeedforwardError(
                    f"feedforward solve (vnet={vnet:g}, Omega={forcing_frequency:g}, K={harmonics}): "
                    f"harmonic balance failed at A = {amp:.6g} during the amplitude scan ({exc})"
                ) from None
        x = sol.coefficients
        signed = _vnet_and_gradient(x, grid)[0]
        if abs(signed) > best[0]:
            best = (abs(signed), amp)
        g = abs(signed) - vnet
        if g >= 0.0:
            branch = 1 if signed >= 0.0 else -1
            if previous is None:
                return np.append(x, amp), branch, (0.0, magnitude)
            a_prev, x_prev, g_prev = previous
            lam = g_prev / (g_prev - g) if g != g_prev else 0.5
            return (np.append(x_prev + lam * (x - x_prev), a_prev + lam * (amp - a_prev)),
                    branch, (abs(a_prev), magnitude))
        if magnitude >= limit:
            raise FeedforwardError(
                f"feedforward solve (vnet={vnet:g}, Omega={forcing_frequency:g}, K={harmonics}): "
                f"|v_net| = {vnet:g} m/s is not reached for |A| <= {limit:g} N m (largest "
                f"{best[0]:.6g} m/s at A = {best[1]:.6g} N m)")
        previous = (amp, x, g)
        guess = sol
        magnitude = min(magnitude * SCAN_GROWTH, limit)
