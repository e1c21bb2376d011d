"""Harmonic balance approximation of the sleigh's limit cycle.

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Sections 3-4, equations (6), (7),
(14)-(19).  SI units throughout: ``u`` [m/s], ``omega``/``w`` [rad/s], time [s],
torque ``tau`` [N m], forcing frequency ``Omega`` [rad/s].

Reduced dynamics (paper (6)-(7) with ``-I_r phi'' = tau``)::

    du/dt = b w^2 - (c/m) u
    dw/dt = (-m b u w + tau) / alpha,      alpha = I + I_r + m b^2
    tau   = A sin(Omega t)

Ansatz with ``K`` harmonic pairs.  The limit cycle has the symmetry
``t -> t + T/2, w -> -w, tau -> -tau`` (``u`` unchanged), so ``u`` carries the
mean and the even harmonics and ``w`` only the odd harmonics::

    u(t) = u_c + sum_{k=1..K} [ s_k sin(2k Omega t) + c_k cos(2k Omega t) ]
    w(t) =       sum_{k=1..K} [ p_k sin((2k-1) Omega t) + q_k cos((2k-1) Omega t) ]

For ``K = 1`` this is exactly the paper's (14)-(15) with
``(s_1, c_1, p_1, q_1) = (A_u, B_u, A_w, B_w)``.

Unknown vector ordering (length ``4K + 1``)::

    [u_c, s_1, c_1, ..., s_K, c_K, p_1, q_1, ..., p_K, q_K]

Balance equations.  With the force/torque residuals of the two equations of motion::

    f_u = m b w^2 - c u - m du/dt          [N]
    f_w = tau - m b u w - alpha dw/dt      [N m]

the equations are ``R = 0`` with ``R = [2 <f_u>, 4 <f_u sin 2k Omega t>, 4 <f_u cos 2k Omega t>,
4 <f_w sin (2k-1) Omega t>, 4 <f_w cos (2k-1) Omega t>]`` (``<.>`` = period mean),
i.e. twice the Fourier coefficients.  This scaling is chosen so that for ``K = 1``
the five components are *literally* ``RHS - LHS`` of the paper's (16a)-(16e)::

    (16a)  0               = m b (A_w^2 + B_w^2) - 2 c u_c
    (16b) -4 m Omega B_u   = 2 m b A_w B_w - 2 c A_u
    (16c)  4 m Omega A_u   = m b (B_w^2 - A_w^2) - 2 c B_u
    (16d) -2 alpha Omega B_w = -m b A_u B_w + m b A_w B_u - 2 m b A_w u_c + 2 A
    (16e)  2 alpha Omega A_w = -m b A_u A_w - m b B_u B_w - 2 m b B_w u_c

Derived here for general ``m, b, c, alpha``: (16a)-(16e) as printed are exact
(they are the Fourier balances of (6) multiplied by ``2m`` and of (7) multiplied by
``2 alpha``).  Only the paper's intermediate expression for ``du/dt`` just above (14)
is inconsistent in ``m`` (it silently uses ``m = 1``); with ``m = 1`` everything agrees.

Numerics: the Fourier projections are evaluated as a Galerkin projection on a
uniform time grid of ``N >= 6K`` points (we use ``N = 8K + 8``).  The products
``w^2`` and ``u w`` times a test function are trigonometric polynomials of degree
at most ``6K - 1``, for which the uniform rectangle/trapezoid rule is exact, so the
projection (and the Jacobian, the projection of the linearised equations) is exact
up to rounding -- no finite differences and no aliasing.

Why this module is long: it is one solver -- the trigonometric basis, the Galerkin residual
(16), its analytic Jacobian, Newton with amplitude continuation, and the measures (17)-(19)
that read the same coefficients; splitting it would scatter one derivation across files.
About half of its lines are docstrings with the equations.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from typing import Callable, Optional, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import defaults, validation
from ..errors import HarmonicBalanceError
from ..parameters import SleighParameters

__all__ = [
    "HarmonicBalanceError",
    "HarmonicBalanceSolution",
    "GalerkinGrid",
    "NewtonResult",
    "LimitCycleMeasures",
    "BalanceEvaluation",
    "build_grid",
    "minimum_grid_points",
    "evaluate_balance",
    "balance_residual",
    "balance_jacobian",
    "quasi_linear_guess",
    "newton_solve",
    "solve_harmonic_balance",
    "energy_balance",
    "limit_cycle_measures",
    "hb_error",
    "measures_error",
]

#: Grid points per harmonic pair and extra points of the Galerkin grid (N = 8K + 8 >= 6K).
GRID_POINTS_PER_HARMONIC = 8
GRID_POINTS_EXTRA = 8
#: Amplitude fraction at which the continuation fallback starts.
CONTINUATION_START_FRACTION = 0.1
#: Initial continuation step (fraction of the target amplitude) and the smallest allowed step.
CONTINUATION_STEP = 0.1
CONTINUATION_MIN_STEP = 1e-4
#: Samples per period used to locate the extrema of a multi-harmonic series.
PEAK_SEARCH_POINTS = 4096


# --------------------------------------------------------------------------------------
# Solution container
# --------------------------------------------------------------------------------------


def _trig_series(
    t: NDArray[np.float64],
    forcing_frequency: float,
    multiples: NDArray[np.float64],
    pairs: NDArray[np.float64],
    derivative: int = 0,
) -> NDArray[np.float64]:
    """Evaluate ``sum_k s_k sin(n_k Omega t) + c_k cos(n_k Omega t)`` (or its derivative)."""
    phase = np.multiply.outer(t, multiples * forcing_frequency)  # shape t.shape + (K,)
    freq = multiples * forcing_frequency
    s, c = pairs[:, 0], pairs[:, 1]
    sin, cos = np.sin(phase), np.cos(phase)
    if derivative == 0:
        terms = s * sin + c * cos
    elif derivative == 1:
        terms = freq * (s * cos - c * sin)
    elif derivative == 2:
        terms = -(freq**2) * (s * sin + c * cos)
    else:  # pragma: no cover - internal use only
        raise ValueError("derivative must be 0, 1 or 2")
    return terms.sum(axis=-1)


def _u_multiples(harmonics: int) -> NDArray[np.float64]:
    return 2.0 * np.arange(1, harmonics + 1, dtype=float)


def _w_multiples(harmonics: int) -> NDArray[np.float64]:
    return 2.0 * np.arange(1, harmonics + 1, dtype=float) - 1.0


@dataclass(frozen=True, eq=False)
class HarmonicBalanceSolution:
    """A ``K``-harmonic approximation of the limit cycle (paper (14)-(15) for ``K = 1``).

    Attributes:
        amplitude: torque amplitude ``A`` [N m] of ``tau = A sin(Omega t)``.
        forcing_frequency: forcing frequency ``Omega`` [rad/s].
        harmonics: number ``K`` of harmonic pairs.
        u_mean: mean longitudinal velocity ``u_c`` [m/s].
        u_harmonics: shape ``(K, 2)``; row ``k-1`` = ``[sin, cos]`` coefficients of ``u``
            at ``2k Omega`` [m/s].
        omega_harmonics: shape ``(K, 2)``; row ``k-1`` = ``[sin, cos]`` coefficients of the
            angular velocity ``w`` at ``(2k-1) Omega`` [rad/s].
        iterations: Newton-Raphson iterations used (including continuation stages).
        residual: max-abs norm of the balance equations at the solution
            (units of (16): N for the ``u`` rows, N m for the ``w`` rows).

    Arrays are stored as read-only copies; equality is identity (``eq=False``).
    """

    amplitude: float
    forcing_frequency: float
    harmonics: int
    u_mean: float
    u_harmonics: NDArray[np.float64]
    omega_harmonics: NDArray[np.float64]
    iterations: int
    residual: float

    def __post_init__(self) -> None:
        harmonics = operator.index(self.harmonics)
        object.__setattr__(self, "harmonics", harmonics)
        for name in ("u_harmonics", "omega_harmonics"):
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape != (harmonics, 2):
                raise HarmonicBalanceError(
                    f"{name} must have shape ({harmonics}, 2), got {arr.shape}"
                )
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        for name in ("amplitude", "forcing_frequency", "u_mean", "residual"):
            object.__setattr__(self, name, float(getattr(self, name)))

    # -- construction helpers ---------------------------------------------------------

    @classmethod
    def from_coefficients(
        cls,
        coefficients: ArrayLike,
        amplitude: float,
        forcing_frequency: float,
        iterations: int = 0,
        residual: float = math.nan,
    ) -> "HarmonicBalanceSolution":
        """Build a solution from a flat unknown vector of length ``4K + 1`` (module ordering)."""
        x = np.asarray(coefficients, dtype=float).ravel()
        if x.size < 5 or (x.size - 1) % 4 != 0:
            raise HarmonicBalanceError(
                f"coefficient vector must have length 4K+1 (K >= 1), got {x.size}"
            )
        k = (x.size - 1) // 4
        return cls(
            amplitude=amplitude,
            forcing_frequency=forcing_frequency,
            harmonics=k,
            u_mean=float(x[0]),
            u_harmonics=x[1 : 1 + 2 * k].reshape(k, 2),
            omega_harmonics=x[1 + 2 * k :].reshape(k, 2),
            iterations=iterations,
            residual=residual,
        )

    @property
    def coefficients(self) -> NDArray[np.float64]:
        """Flat unknown vector ``[u_c, s_1, c_1, ..., p_1, q_1, ...]`` (length ``4K + 1``)."""
        return np.concatenate(
            ([self.u_mean], self.u_harmonics.ravel(), self.omega_harmonics.ravel())
        )

    @property
    def period(self) -> float:
        """Forcing period ``T = 2 pi / Omega`` [s]."""
        return 2.0 * math.pi / self.forcing_frequency

    # -- the paper's named coefficients (first pairs) -----------------------------------

    @property
    def u_c(self) -> float:
        """Mean longitudinal velocity ``u_c`` [m/s] (paper (14))."""
        return self.u_mean

    @property
    def A_u(self) -> float:
        """``sin(2 Omega t)`` coefficient of ``u`` [m/s] (paper (14))."""
        return float(self.u_harmonics[0, 0])

    @property
    def B_u(self) -> float:
        """``cos(2 Omega t)`` coefficient of ``u`` [m/s] (paper (14))."""
        return float(self.u_harmonics[0, 1])

    @property
    def A_w(self) -> float:
        """``sin(Omega t)`` coefficient of ``w`` [rad/s] (paper (15))."""
        return float(self.omega_harmonics[0, 0])

    @property
    def B_w(self) -> float:
        """``cos(Omega t)`` coefficient of ``w`` [rad/s] (paper (15))."""
        return float(self.omega_harmonics[0, 1])

    @property
    def C_u(self) -> float:
        """Amplitude ``sqrt(A_u^2 + B_u^2)`` of the first ``u`` harmonic [m/s] (paper, before (17))."""
        return math.hypot(self.A_u, self.B_u)

    @property
    def C_w(self) -> float:
        """Amplitude ``sqrt(A_w^2 + B_w^2)`` of the first ``w`` harmonic [rad/s] (paper, before (17))."""
        return math.hypot(self.A_w, self.B_w)

    # -- evaluation ---------------------------------------------------------------------

    def u(self, t: ArrayLike) -> NDArray[np.float64]:
        """Longitudinal velocity ``u(t)`` [m/s] at times ``t`` [s] (array in, array out)."""
        tt = np.asarray(t, dtype=float)
        out = self.u_mean + _trig_series(
            tt, self.forcing_frequency, _u_multiples(self.harmonics), self.u_harmonics
        )
        return out[()]

    def w(self, t: ArrayLike) -> NDArray[np.float64]:
        """Angular velocity ``w(t) = dtheta/dt`` [rad/s] at times ``t`` [s]."""
        tt = np.asarray(t, dtype=float)
        out = _trig_series(tt, self.forcing_frequency, _w_multiples(self.harmonics), self.omega_harmonics)
        return out[()]

    def theta(self, t: ArrayLike, theta_mean: float = 0.0) -> NDArray[np.float64]:
        """Heading ``theta(t)`` [rad]: the zero-mean antiderivative of ``w`` plus ``theta_mean``.

        ``theta_mean`` is the paper's asymptotic heading ``theta_c`` (not predicted by HB).
        """
        tt = np.asarray(t, dtype=float)
        mult = _w_multiples(self.harmonics)
        freq = mult * self.forcing_frequency
        p, q = self.omega_harmonics[:, 0], self.omega_harmonics[:, 1]
        anti = np.column_stack((q / freq, -p / freq))  # [sin, cos] coefficients of theta
        out = theta_mean + _trig_series(tt, self.forcing_frequency, mult, anti)
        return out[()]


# --------------------------------------------------------------------------------------
# Galerkin grid, residual and analytic Jacobian
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class GalerkinGrid:
    """Uniform time grid over one period and the basis/projection matrices on it.

    Attributes:
        harmonics: ``K``.
        forcing_frequency: forcing frequency ``Omega`` [rad/s].
        times: ``N`` uniform samples ``t_j = j T / N`` [s].
        u_basis, u_basis_dot: ``(N, 2K+1)`` values of the ``u`` basis and its time derivative.
        w_basis, w_basis_dot: ``(N, 2K)`` values of the ``w`` basis and its time derivative.
        theta_basis: ``(N, 2K)`` zero-mean antiderivative of the ``w`` basis (``theta = theta_basis @ x_w``).
        u_projector: ``(2K+1, N)``; ``u_projector @ f`` = ``[2<f>, 4<f sin>, 4<f cos>, ...]``.
        w_projector: ``(2K, N)``; ``w_projector @ f`` = ``[4<f sin>, 4<f cos>, ...]``.
        forcing: ``sin(Omega t_j)``, the torque profile per unit amplitude.
    """

    harmonics: int
    forcing_frequency: float
    times: NDArray[np.float64]
    u_basis: NDArray[np.float64]
    u_basis_dot: NDArray[np.float64]
    w_basis: NDArray[np.float64]
    w_basis_dot: NDArray[np.float64]
    theta_basis: NDArray[np.float64]
    u_projector: NDArray[np.float64]
    w_projector: NDArray[np.float64]
    forcing: NDArray[np.float64]

    @property
    def n_points(self) -> int:
        """Number of grid points ``N``."""
        return int(self.times.size)

    @property
    def n_u(self) -> int:
        """Number of ``u`` unknowns, ``2K + 1``."""
        return 2 * self.harmonics + 1


def _pair_basis(
    t: NDArray[np.float64], forcing_frequency: float, multiples: NDArray[np.float64]
) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Interleaved ``[sin, cos]`` columns, their time derivatives and zero-mean antiderivatives."""
    freq = multiples * forcing_frequency
    phase = np.outer(t, freq)
    s, c = np.sin(phase), np.cos(phase)
    n, k = phase.shape
    val = np.empty((n, 2 * k))
    der = np.empty((n, 2 * k))
    anti = np.empty((n, 2 * k))
    val[:, 0::2], val[:, 1::2] = s, c
    der[:, 0::2], der[:, 1::2] = freq * c, -freq * s
    anti[:, 0::2], anti[:, 1::2] = -c / freq, s / freq
    return val, der, anti


def minimum_grid_points(harmonics: int) -> int:
    """Grid size ``8K + 8`` used by the solver (exactness needs ``N >= 6K``)."""
    return GRID_POINTS_PER_HARMONIC * harmonics + GRID_POINTS_EXTRA


def build_grid(harmonics: int, forcing_frequency: float, n_points: Optional[int] = None) -> GalerkinGrid:
    """Build the Galerkin grid for ``K`` harmonics at frequency ``Omega`` [rad/s].

    ``n_points`` defaults to ``8K + 8``; any ``n_points >= 6K`` gives exact projections
    of the balance equations (larger grids are used by the feedforward quadrature).
    """
    k = operator.index(harmonics)
    n = minimum_grid_points(k) if n_points is None else operator.index(n_points)
    if n < 6 * k:
        raise HarmonicBalanceError(f"n_points must be >= 6K = {6 * k}, got {n}")
    t = np.arange(n, dtype=float) * (2.0 * math.pi / (forcing_frequency * n))
    wu, wu_dot, _ = _pair_basis(t, forcing_frequency, _u_multiples(k))
    u_basis = np.column_stack((np.ones(n), wu))
    u_basis_dot = np.column_stack((np.zeros(n), wu_dot))
    w_basis, w_basis_dot, theta_basis = _pair_basis(t, forcing_frequency, _w_multiples(k))
    u_weights = np.full(2 * k + 1, 4.0 / n)
    u_weights[0] = 2.0 / n
    u_projector = u_weights[:, None] * u_basis.T
    w_projector = (4.0 / n) * w_basis.T
    arrays = (u_basis, u_basis_dot, w_basis, w_basis_dot, theta_basis, u_projector, w_projector)
    for arr in arrays:
        arr.setflags(write=False)
    forcing = np.sin(forcing_frequency * t)
    forcing.setflags(write=False)
    t.setflags(write=False)
    return GalerkinGrid(
        harmonics=k,
        forcing_frequency=float(forcing_frequency),
        times=t,
        u_basis=u_basis,
        u_basis_dot=u_basis_dot,
        w_basis=w_basis,
        w_basis_dot=w_basis_dot,
        theta_basis=theta_basis,
        u_projector=u_projector,
        w_projector=w_projector,
        forcing=forcing,
    )


@dataclass(frozen=True, eq=False)
class BalanceEvaluation:
    """Balance residual ``R``, Jacobian ``dR/dx``, ``dR/dA`` and the term scale (see :func:`evaluate_balance`)."""

    residual: NDArray[np.float64]
    jacobian: Optional[NDArray[np.float64]]
    amplitude_derivative: NDArray[np.float64]
    scale: float


def evaluate_balance(
    x: NDArray[np.float64],
    amplitude: float,
    grid: GalerkinGrid,
    params: SleighParameters,
    with_jacobian: bool = True,
) -> BalanceEvaluation:
    """Residual ``R`` (RHS - LHS of (16)), analytic Jacobian ``dR/dx`` and ``dR/dA`` on ``grid``.

    ``x`` is the unknown vector (length ``4K + 1``), ``amplitude`` ``A`` [N m].  ``scale`` is
    ``max(1, |A|, max|m b w^2|, max|c u|, max|m b u w|)``, used for the relative tolerance.
    """
    m, b, c, alpha = params.mass, params.wheel_offset, params.damping, params.alpha
    nu = grid.n_u
    xu, xw = x[:nu], x[nu:]
    u = grid.u_basis @ xu
    u_dot = grid.u_basis_dot @ xu
    w = grid.w_basis @ xw
    w_dot = grid.w_basis_dot @ xw
    tau = amplitude * grid.forcing
    f_u = m * b * w * w - c * u - m * u_dot
    f_w = tau - m * b * u * w - alpha * w_dot
    residual = np.concatenate((grid.u_projector @ f_u, grid.w_projector @ f_w))
    amp_der = np.concatenate((np.zeros(nu), grid.w_projector @ grid.forcing))
    scale = max(
        1.0,
        abs(amplitude),
        float(np.max(np.abs(m * b * w * w), initial=0.0)),
        float(np.max(np.abs(c * u), initial=0.0)),
        float(np.max(np.abs(m * b * u * w), initial=0.0)),
    )
    jac: Optional[NDArray[np.float64]] = None
    if with_jacobian:
        # Linearisation of f_u, f_w on the grid, then projection (exact on this grid).
        dfu_du = -c * grid.u_basis - m * grid.u_basis_dot
        dfu_dw = (2.0 * m * b * w)[:, None] * grid.w_basis
        dfw_du = (-m * b * w)[:, None] * grid.u_basis
        dfw_dw = (-m * b * u)[:, None] * grid.w_basis - alpha * grid.w_basis_dot
        jac = np.block(
            [
                [grid.u_projector @ dfu_du, grid.u_projector @ dfu_dw],
                [grid.w_projector @ dfw_du, grid.w_projector @ dfw_dw],
            ]
        )
    return BalanceEvaluation(residual=residual, jacobian=jac, amplitude_derivative=amp_der, scale=scale)


def _as_unknowns(coefficients: ArrayLike, harmonics: int) -> NDArray[np.float64]:
    x = np.asarray(coefficients, dtype=float).ravel()
    if x.size != 4 * harmonics + 1:
        raise HarmonicBalanceError(
            f"expected {4 * harmonics + 1} coefficients for K={harmonics}, got {x.size}"
        )
    return x


def balance_residual(
    coefficients: ArrayLike,
    amplitude: float,
    forcing_frequency: float,
    harmonics: int = 1,
    params: SleighParameters = SleighParameters(),
) -> NDArray[np.float64]:
    """Residual of the balance equations, ``RHS - LHS`` of (16a)-(16e) for ``K = 1``.

    Args:
        coefficients: unknown vector of length ``4K + 1`` (module ordering).
        amplitude: torque amplitude ``A`` [N m].
        forcing_frequency: forcing frequency ``Omega`` [rad/s].
        harmonics: ``K``.
        params: sleigh parameters.

    Returns:
        ``R`` of length ``4K + 1`` (N for the ``u`` rows, N m for the ``w`` rows).
    """
    k = _validate_harmonics(harmonics)
    x = _as_unknowns(coefficients, k)
    grid = build_grid(k, _validate_omega(forcing_frequency))
    return evaluate_balance(x, float(amplitude), grid, params, with_jacobian=False).residual


def balance_jacobian(
    coefficients: ArrayLike,
    amplitude: float,
    forcing_frequency: float,
    harmonics: int = 1,
    params: SleighParameters = SleighParameters(),
) -> NDArray[np.float64]:
    """Analytic Jacobian ``dR/dx`` (shape ``(4K+1, 4K+1)``) of :func:`balance_residual`."""
    k = _validate_harmonics(harmonics)
    x = _as_unknowns(coefficients, k)
    grid = build_grid(k, _validate_omega(forcing_frequency))
    jac = evaluate_balance(x, float(amplitude), grid, params).jacobian
    assert jac is not None
    return jac


# --------------------------------------------------------------------------------------
# Newton-Raphson
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class NewtonResult:
    """Outcome of :func:`newton_solve`.

    Attributes:
        x: final iterate.
        iterations: number of Newton updates performed.
        residual: max-abs residual at ``x``.
        converged: whether ``residual <= tol * scale`` was reached.
        message: one-line description of the outcome.
    """

    x: NDArray[np.float64]
    iterations: int
    residual: float
    converged: bool
    message: str


def newton_solve(
    function: Callable[[NDArray[np.float64]], Tuple[NDArray[np.float64], NDArray[np.float64], float]],
    x0: ArrayLike,
    tol: float,
    max_iterations: int,
) -> NewtonResult:
    """Plain (undamped) Newton-Raphson iteration.

    ``function(x)`` returns ``(R, J, scale)``; convergence when ``max|R| <= tol * scale``
    (``scale >= 1`` is the magnitude of the largest term of the equations, so ``tol`` is an
    absolute tolerance for O(1) problems and relative for large forcing).
    """
    x = np.array(x0, dtype=float)
    residual = math.inf
    for iteration in range(max_iterations + 1):
        r, jac, scale = function(x)
        residual = float(np.max(np.abs(r)))
        if not math.isfinite(residual):
            return NewtonResult(x, iteration, residual, False, "non-finite residual")
        if residual <= tol * scale:
            return NewtonResult(x, iteration, residual, True, "converged")
        if iteration == max_iterations:
            break
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            return NewtonResult(x, iteration, residual, False, "singular Jacobian")
        if not np.all(np.isfinite(step)):
            return NewtonResult(x, iteration, residual, False, "non-finite Newton step")
        x = x + step
    return NewtonResult(
        x,
        max_iterations,
        residual,
        False,
        f"no convergence in {max_iterations} iterations (residual {residual:.3e})",
    )


# --------------------------------------------------------------------------------------
# Input validation and initial guess
# --------------------------------------------------------------------------------------


def _validate_omega(forcing_frequency: object) -> float:
    return validation.positive(forcing_frequency, "omega", HarmonicBalanceError, " rad/s")


def _validate_harmonics(harmonics: object) -> int:
    return validation.integer(harmonics, "harmonics", HarmonicBalanceError,
                              maximum=defaults.MAX_HARMONICS)


def _validate_solver_controls(tol: object, max_iterations: object) -> Tuple[float, int]:
    return (validation.positive(tol, "tol", HarmonicBalanceError),
            validation.integer(max_iterations, "max_iterations", HarmonicBalanceError))


def _validate_params(params: object) -> SleighParameters:
    if not isinstance(params, SleighParameters):
        raise HarmonicBalanceError(f"params must be SleighParameters, got {type(params).__name__}")
    if params.damping <= 0.0:
        raise HarmonicBalanceError("params.damping must be > 0: without dissipation there is no limit cycle")
    if params.alpha <= 0.0:
        raise HarmonicBalanceError("params.alpha = I + I_r + m b^2 must be > 0")
    return params


def quasi_linear_guess(
    amplitude: float, forcing_frequency: float, harmonics: int = 1, params: SleighParameters = SleighParameters()
) -> NDArray[np.float64]:
    """Describing-function initial guess (first harmonics only, higher ones zero).

    ``w`` is the steady response of ``alpha dw/dt + gamma w = A sin(Omega t)`` with the
    effective damping ``gamma = m b u_c``; ``u_c = m b C_w^2 / (2c)`` from (16a) with
    ``C_w^2 = A^2 / (alpha^2 Omega^2 + gamma^2)``, i.e. the unique real root of
    ``m^2 b^2 u^3 + alpha^2 Omega^2 u - m b A^2 / (2c) = 0``.  The ``2 Omega`` part of ``u``
    is the linear response of ``m du/dt + c u = m b [w^2]_{2 Omega}``.
    For small ``A`` this reduces to the linearisation ``w = -A/(alpha Omega) cos(Omega t)``.
    """
    m, b, c, alpha = params.mass, params.wheel_offset, params.damping, params.alpha
    a = float(amplitude)
    roots = np.roots([m * m * b * b, 0.0, (alpha * forcing_frequency) ** 2, -m * b * a * a / (2.0 * c)])
    real = roots[np.argmin(np.abs(roots.imag))].real if roots.size else 0.0
    gamma = m * b * real
    den = gamma * gamma + (alpha * forcing_frequency) ** 2
    aw = gamma * a / den
    bw = -alpha * forcing_frequency * a / den
    uc = m * b * (aw * aw + bw * bw) / (2.0 * c)
    f_s = m * b * aw * bw
    f_c = 0.5 * m * b * (bw * bw - aw * aw)
    lin = np.array([[c, -2.0 * forcing_frequency * m], [2.0 * forcing_frequency * m, c]])
    au, bu = np.linalg.solve(lin, [f_s, f_c])
    x = np.zeros(4 * harmonics + 1)
    x[0], x[1], x[2] = uc, au, bu
    x[2 * harmonics + 1], x[2 * harmonics + 2] = aw, bw
    return x


def _coerce_guess(
    guess: Union["HarmonicBalanceSolution", ArrayLike], harmonics: int
) -> NDArray[np.float64]:
    """Accept a solution of any ``K`` (padded/truncated) or a flat vector of length ``4K+1``."""
    if isinstance(guess, HarmonicBalanceSolution):
        k_in = guess.harmonics
        n = min(k_in, harmonics)
        uh = np.zeros((harmonics, 2))
        wh = np.zeros((harmonics, 2))
        uh[:n] = guess.u_harmonics[:n]
        wh[:n] = guess.omega_harmonics[:n]
        return np.concatenate(([guess.u_mean], uh.ravel(), wh.ravel()))
    x = np.asarray(guess, dtype=float).ravel()
    if x.size != 4 * harmonics + 1:
        raise HarmonicBalanceError(
            f"initial_guess must have length 4K+1 = {4 * harmonics + 1}, got {x.size}"
        )
    if not np.all(np.isfinite(x)):
        raise HarmonicBalanceError("initial_guess must be finite")
    return x


# --------------------------------------------------------------------------------------
# Solver
# --------------------------------------------------------------------------------------


def _newton_at(
    amplitude: float,
    x0: NDArray[np.float64],
    grid: GalerkinGrid,
    params: SleighParameters,
    tol: float,
    max_iterations: int,
) -> NewtonResult:
    def function(x: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64], float]:
        ev = evaluate_balance(x, amplitude, grid, params)
        assert ev.jacobian is not None
        return ev.residual, ev.jacobian, ev.scale

    return newton_solve(function, x0, tol, max_iterations)


def _continuation(
    amplitude: float,
    grid: GalerkinGrid,
    params: SleighParameters,
    tol: float,
    max_iterations: int,
) -> Tuple[NewtonResult, int]:
    """Natural-parameter continuation in ``A`` from ``A * 0.1`` with a secant predictor."""
    k = grid.harmonics
    total = 0
    frac = CONTINUATION_START_FRACTION
    while True:
        res = _newton_at(frac * amplitude, quasi_linear_guess(frac * amplitude, grid.forcing_frequency, k, params),
                         grid, params, tol, max_iterations)
        total += res.iterations
        if res.converged:
            break
        frac *= 0.5
        if frac < CONTINUATION_MIN_STEP:
            return res, total
    history = [(frac, res.x)]
    step = CONTINUATION_STEP
    while frac < 1.0:
        target = min(1.0, frac + step)
        if len(history) >= 2:
            (f0, x0), (f1, x1) = history[-2], history[-1]
            guess = x1 + (x1 - x0) * (target - f1) / (f1 - f0)
        else:
            guess = history[-1][1]
        trial = _newton_at(target * amplitude, guess, grid, params, tol, max_iterations)
        total += trial.iterations
        if trial.converged:
            frac = target
            history.append((frac, trial.x))
            res = trial
            step *= 1.5
        else:
            step *= 0.5
            if step < CONTINUATION_MIN_STEP:
                return trial, total
    return res, total


def solve_harmonic_balance(
    amplitude: float,
    forcing_frequency: float,
    harmonics: int = 1,
    params: SleighParameters = SleighParameters(),
    initial_guess: Optional[Union[HarmonicBalanceSolution, ArrayLike]] = None,
    tol: float = 1e-12,
    max_iterations: int = 50,
) -> HarmonicBalanceSolution:
    """Solve the ``K``-harmonic balance equations ((16a)-(16e) for ``K = 1``) by Newton-Raphson.

    Args:
        amplitude: torque amplitude ``A`` [N m] of ``tau = A sin(Omega t)``.
        forcing_frequency: forcing frequency ``Omega`` [rad/s], > 0.
        harmonics: number ``K >= 1`` of harmonic pairs.
        params: sleigh parameters (``damping > 0`` required).
        initial_guess: a :class:`HarmonicBalanceSolution` (any ``K``; padded with zeros or
            truncated) or a flat vector of length ``4K + 1``.  Default: the describing-function
            guess :func:`quasi_linear_guess`; if Newton fails from it, continuation in the
            amplitude from ``0.1 A`` is used (``iterations`` then counts all stages).
        tol: convergence when ``max|R| <= tol * scale`` (``scale = max(1, |A|, largest term)``).
        max_iterations: Newton iterations allowed per solve.

    Returns:
        The converged :class:`HarmonicBalanceSolution`.

    Raises:
        HarmonicBalanceError: invalid input or no convergence.

    Examples:
        The paper's Section 4 case, ``A = 2`` N m at ``Omega = 1`` rad/s: the mean speed
        ``u_c`` [m/s] and the first harmonics of ``u`` and ``omega`` of (16a)-(16e).

        >>> from harness import solve_harmonic_balance
        >>> cycle = solve_harmonic_balance(2.0, 1.0)
        >>> round(cycle.u_mean, 4)
        0.6341
        >>> [round(float(c), 4) for c in (*cycle.u_harmonics[0], *cycle.omega_harmonics[0])]
        [0.1103, 0.1071, 0.2069, -0.7689]
    """
    a = validation.finite(amplitude, "amplitude", HarmonicBalanceError)
    frequency = _validate_omega(forcing_frequency)
    k = _validate_harmonics(harmonics)
    params = _validate_params(params)
    tol, max_iterations = _validate_solver_controls(tol, max_iterations)
    with validation.numerical_failures(HarmonicBalanceError,
                                       f"harmonic balance (A={a:g}, Omega={frequency:g}, K={k})"):
        return _solve(a, frequency, k, params, initial_guess, tol, max_iterations)


def _solve(a: float, frequency: float, k: int, params: SleighParameters,
           initial_guess: Optional[Union[HarmonicBalanceSolution, ArrayLike]], tol: float,
           max_iterations: int) -> HarmonicBalanceSolution:
    """:func:`solve_harmonic_balance` on validated input."""
    grid = build_grid(k, frequency)

    if initial_guess is not None:
        res = _newton_at(a, _coerce_guess(initial_guess, k), grid, params, tol, max_iterations)
        iterations = res.iterations
        if not res.converged:
            raise HarmonicBalanceError(
                f"harmonic balance (A={a:g}, Omega={frequency:g}, K={k}) from the given guess: {res.message}"
            )
    else:
        res = _newton_at(a, quasi_linear_guess(a, frequency, k, params), grid, params, tol, max_iterations)
        iterations = res.iterations
        if not res.converged:
            res, extra = _continuation(a, grid, params, tol, max_iterations)
            iterations += extra
            if not res.converged:
                raise HarmonicBalanceError(
                    f"harmonic balance (A={a:g}, Omega={frequency:g}, K={k}) did not converge, "
                    f"even with amplitude continuation: {res.message}"
                )
    return HarmonicBalanceSolution.from_coefficients(
        res.x, amplitude=a, forcing_frequency=frequency, iterations=iterations, residual=res.residual
    )


# --------------------------------------------------------------------------------------
# Post-processing: energy balance (18)-(19) and the error measure (17)
# --------------------------------------------------------------------------------------


def energy_balance(
    solution: HarmonicBalanceSolution, params: SleighParameters = SleighParameters()
) -> float:
    """Paper's (18): ``Delta E = A A_w - c (A_u^2 + B_u^2 + 2 u_c^2)``, generalised to ``K``.

    Returned value: ``2 <tau w - c u^2>`` [W] (twice the period-mean power input minus
    dissipation), which is the paper's normalisation of (18); the energy change over
    one period of (11) is ``(T/2)`` times this.  For ``K`` harmonics::

        Delta E = A p_1 - c (2 u_c^2 + sum_k (s_k^2 + c_k^2))

    (only the ``sin(Omega t)`` coefficient ``p_1 = A_w`` of ``w`` correlates with the torque;
    the expression does not involve ``m``).

    It vanishes on any harmonic-balance solution, for every ``K`` and ``m`` (paper (19)
    for ``K = 1``): the kinetic energy ``E = m u^2/2 + alpha w^2/2`` satisfies
    ``u f_u + w f_w = tau w - c u^2 - dE/dt``, and since ``u`` and ``w`` lie in the trial
    space the Galerkin projections give the exact identity
    ``Delta E = u_c R_0 + (1/2) sum_j x_j R_j`` (sum over all harmonic coefficients
    ``x_j`` and their balance residuals ``R_j``, module scaling).  Hence ``Delta E`` is
    zero to the Newton tolerance (the paper's ``(X_1 + X_2)/2`` combination is this
    identity for ``K = 1``, with ``R(16a)`` multiplying ``u_c``).
    """
    c = params.damping
    u_power = float(np.sum(solution.u_harmonics**2))
    return solution.amplitude * solution.A_w - c * (2.0 * solution.u_mean**2 + u_power)


@dataclass(frozen=True)
class LimitCycleMeasures:
    """Period mean and half peak-to-peak amplitudes of ``u`` [m/s] and ``w`` [rad/s]."""

    u_mean: float
    u_amplitude: float
    w_amplitude: float


def limit_cycle_measures(u_samples: ArrayLike, w_samples: ArrayLike) -> LimitCycleMeasures:
    """``u_c*``, ``C_u*``, ``C_w*`` of (17) from uniform samples over exactly one period.

    The samples must be ``t_0 + j T / N``, ``j = 0..N-1`` (endpoint excluded), so the
    arithmetic mean is the (spectrally accurate) trapezoidal period mean.
    ``C* = (max - min) / 2``, half the peak-to-peak value over the period.
    """
    u = np.asarray(u_samples, dtype=float).ravel()
    w = np.asarray(w_samples, dtype=float).ravel()
    if u.size < 2 or w.size < 2:
        raise HarmonicBalanceError("need at least two samples of u and w over one period")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(w))):
        raise HarmonicBalanceError("u and w samples must be finite")
    return LimitCycleMeasures(
        u_mean=float(np.mean(u)),
        u_amplitude=0.5 * float(np.max(u) - np.min(u)),
        w_amplitude=0.5 * float(np.max(w) - np.min(w)),
    )


def _half_peak_to_peak(
    mean: float, forcing_frequency: float, multiples: NDArray[np.float64], pairs: NDArray[np.float64]
) -> float:
    """Half peak-to-peak of a trigonometric series over one period (dense grid + Newton polish)."""
    period = 2.0 * math.pi / forcing_frequency
    t = np.arange(PEAK_SEARCH_POINTS) * (period / PEAK_SEARCH_POINTS)
    f = mean + _trig_series(t, forcing_frequency, multiples, pairs)
    extrema = []
    for idx in (int(np.argmax(f)), int(np.argmin(f))):
        tk = float(t[idx])
        for _ in range(8):
            d1 = float(_trig_series(np.array(tk), forcing_frequency, multiples, pairs, 1))
            d2 = float(_trig_series(np.array(tk), forcing_frequency, multiples, pairs, 2))
            if d2 == 0.0:
                break
            step = -d1 / d2
            step = max(-period / PEAK_SEARCH_POINTS, min(period / PEAK_SEARCH_POINTS, step))
            tk += step
            if abs(step) < 1e-15 * period:
                break
        extrema.append(mean + float(_trig_series(np.array(tk), forcing_frequency, multiples, pairs)))
    fmax = max(extrema[0], float(np.max(f)))
    fmin = min(extrema[1], float(np.min(f)))
    return 0.5 * (fmax - fmin)


def hb_error(
    solution: HarmonicBalanceSolution, u_samples: ArrayLike, w_samples: ArrayLike
) -> float:
    """Paper's (17): ``e = sqrt((u_c - u_c*)^2 + (C_u - C_u*)^2 + (C_w - C_w*)^2)``.

    ``u_samples``/``w_samples`` are simulated ``u`` [m/s] and ``w`` [rad/s] sampled
    uniformly over exactly one period of the limit cycle (endpoint excluded); see
    :func:`limit_cycle_measures` for ``u_c*`` (period mean) and ``C*`` (half peak-to-peak).

    For ``K = 1`` the HB side uses the paper's ``C_u = sqrt(A_u^2 + B_u^2)`` and
    ``C_w = sqrt(A_w^2 + B_w^2)`` (which equal the half peak-to-peak of the pure sinusoids).
    For ``K > 1`` the HB side uses the half peak-to-peak of the full series, so that both
    sides measure the same quantity and ``e -> 0`` as ``K`` grows.
    """
    return measures_error(solution, limit_cycle_measures(u_samples, w_samples))


def measures_error(solution: HarmonicBalanceSolution, measured: LimitCycleMeasures) -> float:
    """Paper's (17) against already measured ``u_c*``, ``C_u*``, ``C_w*`` (see :func:`hb_error`)."""
    if solution.harmonics == 1:
        cu, cw = solution.C_u, solution.C_w
    else:
        k = solution.harmonics
        cu = _half_peak_to_peak(solution.u_mean, solution.forcing_frequency, _u_multiples(k), solution.u_harmonics)
        cw = _half_peak_to_peak(0.0, solution.forcing_frequency, _w_multiples(k), solution.omega_harmonics)
    return math.sqrt(
        (solution.u_mean - measured.u_mean) ** 2 + (cu - measured.u_amplitude) ** 2
        + (cw - measured.w_amplitude) ** 2
    )
