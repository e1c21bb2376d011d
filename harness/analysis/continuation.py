"""Pseudo-arclength continuation of the forced sleigh's limit cycle through the FMU's period map.

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle analysis of
the dissipative Chaplygin sleigh", Section 7 (Figs. 10 and 12).  SI units: ``u`` [m/s],
``w`` [rad/s], the amplitude ``A`` of ``tau = A sin(Omega t)`` [N m], the forcing frequency
``Omega`` [rad/s].

The periodic orbit of the reduced ``(u, w)`` system (paper (6)-(7)) is a fixed point of the
stroboscopic map ``P(x; p)`` of :mod:`harness.analysis.limit_cycle` (one ``fmi2DoStep`` per
period), ``p`` being ``A`` or ``Omega`` (the other one fixed).  The branch
``z(s) = (u(0), w(0), p)`` of solutions of ``P(x; p) - x = 0`` is followed in its arclength
``s`` (Keller's pseudo-arclength method):

* predictor ``z + h t`` along the unit tangent ``t``, the null vector of the 2x3 Jacobian
  ``[M - I | dP/dp]`` (``M = dP/dx`` the monodromy), oriented as the previous one;
* corrector: Newton on ``P(x; p) - x = 0`` and ``t . (z - z_pred) = 0``;
* the step ``h`` grows (x 1.5) after a corrector of at most 2 iterations and halves after
  one of 5 or more, a failed one, or a tangent that turned by more than ``MAX_TURN`` rad;
  it stays within ``[MIN_STEP, MAX_STEP]`` times the parameter range.

At every branch point the orbit is polished at fixed ``p`` (Newton of
:func:`~harness.analysis.limit_cycle.cycle_from`) and measured: the Floquet multipliers
(eigenvalues of ``M``), ``u_0``, ``C_u``, ``C_w``, ``v_net`` (12) and the signed ``v_net``.
Between branch points:

* **zeros of the signed v_net** (closed paths, Fig. 12): Brent's method in ``p`` to
  ``ZERO_XTOL`` (1e-11 in ``p``, inside the required 1e-9), each evaluation a Newton
  solve at fixed ``p`` from the branch's interpolated state;
* **extrema of v_net** (Fig. 10's maxima): where ``d v_net / ds = 0`` -- away from folds
  ``ds`` and ``dp`` have one sign, so Brent's method on ``d v_net / dp`` (a central
  difference of two fixed-``p`` solves) bracketed by the neighbouring branch points;
* **folds**: the tangent's parameter component ``dp/ds`` changes sign (a multiplier
  crosses +1); located on the cubic Hermite interpolant of ``p(s)``;
* **period doublings**: a real multiplier crosses -1, i.e. ``det(M + I)`` changes sign;
  located by Brent's method on ``det(M + I)`` at fixed ``p``.

Why this module is long: the predictor-corrector loop and the four locators (zeros, extrema,
folds, period doublings) share the branch points, the problem interface and the corrector
(the fold locator re-runs it along a chord); the branch's CSV and PNG writer is its last
section.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from .. import defaults, validation
from ..errors import LimitCycleError
from ..fmu.plant import Plant, open_plant
from .limit_cycle import LimitCycle, cycle_from, find_limit_cycle, period_map_derivatives

__all__ = ["ContinuationError", "BranchPoint", "VnetExtremum", "VnetZero", "BranchEvent", "Branch",
           "continue_limit_cycle", "continue_fixed_points", "PARAMETERS", "MAX_BRANCH_POINTS"]

#: The parameters that can be continued.
PARAMETERS = ("amplitude", "forcing_frequency")
#: Cap of the branch points of one run (a run stops there, marked ``reached_stop=False``).
MAX_BRANCH_POINTS = 20_000
#: Step bounds and first step, relative to ``|stop - start|``.
MIN_STEP = 1e-7
MAX_STEP = 1.0 / 25.0
FIRST_STEP = 1.0 / 100.0
#: Step growth / shrink factors and the corrector iteration counts that trigger them.
GROW, SHRINK = 1.5, 0.5
FAST_CORRECTOR, SLOW_CORRECTOR = 2, 5
MAX_CORRECTOR_ITERATIONS = 8
#: Consecutive rejected steps after which the branch stops (short of ``stop``).
MAX_REJECTED_STEPS = 60
#: Largest angle [rad] between consecutive tangents (a larger turn halves the step).
MAX_TURN = 0.2
#: Root tolerance in the parameter of the zeros of the signed v_net and of the events.
ZERO_XTOL = 1e-11
#: Central-difference step of ``d v_net / dp``, relative to ``max(1, |p|)``.
DERIVATIVE_STEP = 1e-5


class ContinuationError(LimitCycleError):
    """Invalid continuation input (one line naming the bad value), or a start that fails."""


@dataclass(frozen=True)
class BranchPoint:
    """One converged periodic orbit on the branch.

    Attributes:
        parameter: the continued ``A`` [N m] or ``Omega`` [rad/s].
        initial_state: ``(u, w)`` at forcing phase 0 [m/s, rad/s].
        u0, C_u, C_w, vnet, vnet_signed: the measures of
            :class:`~harness.analysis.limit_cycle.LimitCycle` [m/s, rad/s].
        multipliers: the Floquet multipliers (largest modulus first).
        max_multiplier: the largest ``|multiplier|``.
        arclength: ``s`` of the point along the branch (in the units of ``(u, w, p)``).
        tangent: the unit tangent ``(du/ds, dw/ds, dp/ds)``.
        corrector_iterations: the pseudo-arclength Newton iterations that reached it.
    """

    parameter: float
    initial_state: tuple[float, float]
    u0: float
    C_u: float
    C_w: float
    vnet: float
    vnet_signed: float
    multipliers: tuple[complex, ...]
    max_multiplier: float
    arclength: float
    tangent: tuple[float, float, float]
    corrector_iterations: int

    @property
    def det_plus(self) -> float:
        """``det(M + I) = prod (1 + mu)``: changes sign where a real multiplier crosses -1."""
        return float(np.real(np.prod([1.0 + m for m in self.multipliers])))


@dataclass(frozen=True)
class VnetExtremum:
    """A local extremum of v_net along the branch: ``parameter`` [N m or rad/s], ``vnet`` (12)
    and ``vnet_signed`` [m/s] there, and the wall time of locating it [s]."""
    parameter: float
    vnet: float
    vnet_signed: float
    seconds: float


@dataclass(frozen=True)
class VnetZero:
    """A zero of the signed v_net (a closed path): ``parameter``, the closure gap ``vnet``
    (12) [m/s] there and the wall time of locating it [s]."""
    parameter: float
    vnet: float
    seconds: float


@dataclass(frozen=True)
class BranchEvent:
    """A fold or a period doubling at ``parameter``, between branch points ``index`` and
    ``index + 1``, with the multipliers of the nearer one."""
    parameter: float
    index: int
    multipliers: tuple[complex, ...]


@dataclass(frozen=True)
class Branch:
    """A continued branch of limit cycles and what was found along it.

    Attributes:
        parameter: ``"amplitude"`` or ``"forcing_frequency"``, the continued one.
        amplitude, forcing_frequency: the fixed one's value (the continued one is NaN).
        start, stop: the requested range of the parameter.
        points: the branch points, in arclength order.
        vnet_extrema, vnet_zeros, folds, period_doublings: as in the module notes.
        reached_stop: the branch reached ``stop`` (False: it stopped at the step floor or
            the point cap; what was found up to there is kept).
        periods: forcing periods integrated in all.
        wall_time: seconds for the whole run.
    """

    parameter: str
    amplitude: float
    forcing_frequency: float
    start: float
    stop: float
    points: tuple[BranchPoint, ...]
    vnet_extrema: tuple[VnetExtremum, ...]
    vnet_zeros: tuple[VnetZero, ...]
    folds: tuple[BranchEvent, ...]
    period_doublings: tuple[BranchEvent, ...]
    reached_stop: bool
    periods: int
    wall_time: float

    @property
    def max_multiplier_range(self) -> tuple[float, float]:
        """``(min, max)`` over the branch of the largest ``|multiplier|``."""
        values = [p.max_multiplier for p in self.points]
        return (min(values), max(values))

    def summary(self) -> dict:
        """The JSON of ``sleigh continue``: exactly ``points`` (the number of branch points),
        ``vnet_extrema`` (``[[p, vnet], ...]``), ``vnet_zeros`` (``[p, ...]``), ``folds`` and
        ``period_doublings`` (``[p, ...]``) and ``max_multiplier_range`` (``[min, max]``)."""
        return {"points": len(self.points),
                "vnet_extrema": [[e.parameter, e.vnet] for e in self.vnet_extrema],
                "vnet_zeros": [z.parameter for z in self.vnet_zeros],
                "folds": [f.parameter for f in self.folds],
                "period_doublings": [d.parameter for d in self.period_doublings],
                "max_multiplier_range": list(self.max_multiplier_range)}


# -----------------------------------------------------------------------------------------
# The period map as a function of (x, p)
# -----------------------------------------------------------------------------------------


class _Problem:
    """The FMU's period map with the continued parameter as a third unknown."""

    def __init__(self, plant: Plant, parameter: str, fixed: float, tol: float, samples: int) -> None:
        self.plant, self.parameter, self.fixed = plant, parameter, fixed
        self.tol, self.samples = tol, samples
        self.periods = 0

    def forcing(self, p: float) -> tuple[float, float]:
        return (p, self.fixed) if self.parameter == "amplitude" else (self.fixed, p)

    def valid(self, p: float) -> bool:
        return math.isfinite(p) and (self.parameter == "amplitude" or p > 0.0)

    def derivatives(self, x: NDArray[np.float64], p: float, central: bool):
        image, monodromy, d_parameter, periods = period_map_derivatives(
            self.plant, *self.forcing(p), x, self.parameter, central=central)
        self.periods += periods
        return image, monodromy, d_parameter

    def parameter_derivative(self, x: NDArray[np.float64], p: float) -> NDArray[np.float64]:
        """``dP/dp`` by central differences (2 periods)."""
        _, _, d_parameter, periods = period_map_derivatives(
            self.plant, *self.forcing(p), x, self.parameter, with_monodromy=False)
        self.periods += periods
        return d_parameter

    def cycle(self, p: float, guess: Sequence[float]) -> LimitCycle:
        cycle = cycle_from(self.plant, *self.forcing(p), guess, tol=self.tol,
                           samples_per_period=self.samples)
        self.periods += cycle.periods
        return cycle


def _tangent(monodromy: NDArray[np.float64], d_parameter: NDArray[np.float64],
             previous: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit null vector of ``[M - I | dP/dp]`` oriented along ``previous``."""
    jacobian = np.column_stack([monodromy - np.eye(2), d_parameter])
    t = np.cross(jacobian[0], jacobian[1])
    norm = float(np.linalg.norm(t))
    if not math.isfinite(norm) or norm == 0.0:
        return previous
    t = t / norm
    return -t if float(np.dot(t, previous)) < 0.0 else t


def _scaled_residual(x: NDArray[np.float64], image: NDArray[np.float64]) -> float:
    if not np.all(np.isfinite(image)):
        return math.inf
    return float(np.max(np.abs(image - x)) / max(1e-300, float(np.max(np.abs(x)))))


def _correct(problem: _Problem, z_pred: NDArray[np.float64], t: NDArray[np.float64]):
    """Newton on ``P(x; p) - x = 0``, ``t . (z - z_pred) = 0``; (z, iterations) or None."""
    z = z_pred.copy()
    for iteration in range(1, MAX_CORRECTOR_ITERATIONS + 1):
        if not problem.valid(float(z[2])):
            return None
        image, monodromy, d_parameter = problem.derivatives(z[:2], float(z[2]), central=False)
        if not np.all(np.isfinite(image)):
            return None
        residual = np.append(image - z[:2], float(np.dot(t, z - z_pred)))
        jacobian = np.vstack([np.column_stack([monodromy - np.eye(2), d_parameter]), t])
        try:
            dz = np.linalg.solve(jacobian, -residual)
        except np.linalg.LinAlgError:
            return None
        z = z + dz
        scale = max(1.0, float(np.max(np.abs(z))))
        if not np.all(np.isfinite(z)):
            return None
        if float(np.max(np.abs(dz))) <= 1e3 * problem.tol * scale \
                and _scaled_residual(z[:2] - dz[:2], image) <= 1e3 * problem.tol:
            return z, iteration
    return None


def _point(cycle: LimitCycle, p: float, s: float, t: NDArray[np.float64], iterations: int) -> BranchPoint:
    return BranchPoint(parameter=p, initial_state=cycle.initial_state, u0=cycle.u0, C_u=cycle.C_u,
                       C_w=cycle.C_w, vnet=cycle.vnet, vnet_signed=cycle.vnet_signed,
                       multipliers=cycle.multipliers, max_multiplier=cycle.max_multiplier,
                       arclength=s, tangent=(float(t[0]), float(t[1]), float(t[2])),
                       corrector_iterations=iterations)


# -----------------------------------------------------------------------------------------
# Locating what lies between branch points
# -----------------------------------------------------------------------------------------


def _guess(a: BranchPoint, b: BranchPoint, p: float) -> NDArray[np.float64]:
    """The state at ``p`` by linear interpolation between branch points ``a`` and ``b``."""
    span = b.parameter - a.parameter
    weight = 0.0 if span == 0.0 else (p - a.parameter) / span
    return (1.0 - weight) * np.array(a.initial_state) + weight * np.array(b.initial_state)


def _on_branch(problem: _Problem, a: BranchPoint, b: BranchPoint) -> Callable[[float], LimitCycle]:
    def solve(p: float) -> LimitCycle:
        cycle = problem.cycle(p, _guess(a, b, p))
        if not cycle.converged:
            raise ContinuationError(f"no converged cycle at {problem.parameter} = {p!r} between "
                                    f"branch points {a.parameter!r} and {b.parameter!r}")
        return cycle
    return solve


def _brent(function: Callable[[float], float], lo: float, hi: float, xtol: float = ZERO_XTOL) -> float:
    from scipy.optimize import brentq
    return float(brentq(function, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps))


def _monotone(points: Sequence[BranchPoint], *indices: int) -> bool:
    """No fold between the given consecutive branch points (p strictly monotone there)."""
    ps = [points[i].parameter for i in indices]
    steps = np.diff(ps)
    return bool(np.all(steps > 0) or np.all(steps < 0))


def _zeros(problem: _Problem, points: Sequence[BranchPoint], xtol: float = ZERO_XTOL) -> list[VnetZero]:
    found = []
    for k in range(len(points) - 1):
        a, b = points[k], points[k + 1]
        if 0 < k and a.vnet_signed == 0.0 and points[k - 1].vnet_signed * b.vnet_signed < 0.0:
            # an exact zero at a branch point counts only where the sign changes across it (an
            # unresolved motion, Omega = 1e300 or A = 1e-300, is zero everywhere: no path)
            found.append(VnetZero(parameter=a.parameter, vnet=a.vnet, seconds=0.0))
            continue
        if a.vnet_signed * b.vnet_signed >= 0.0 or not _monotone(points, k, k + 1):
            continue
        started = time.perf_counter()
        solve = _on_branch(problem, a, b)
        root = _brent(lambda p: solve(p).vnet_signed, a.parameter, b.parameter, xtol)
        found.append(VnetZero(parameter=root, vnet=solve(root).vnet,
                              seconds=time.perf_counter() - started))
    return found


def _extrema(problem: _Problem, points: Sequence[BranchPoint]) -> list[VnetExtremum]:
    found = []
    for k in range(1, len(points) - 1):
        before, at, after = points[k - 1], points[k], points[k + 1]
        if (at.vnet_signed - before.vnet_signed) * (after.vnet_signed - at.vnet_signed) >= 0.0:
            continue
        if not _monotone(points, k - 1, k, k + 1):
            continue
        started = time.perf_counter()
        # the interpolation between the two branch points around p (p lies in one interval)
        solve_left, solve_right = _on_branch(problem, before, at), _on_branch(problem, at, after)

        def solve(p: float) -> LimitCycle:
            inside_left = (p - before.parameter) * (p - at.parameter) <= 0.0
            return (solve_left if inside_left else solve_right)(p)

        def slope(p: float) -> float:
            h = DERIVATIVE_STEP * max(1.0, abs(p))
            return (solve(p + h).vnet_signed - solve(p - h).vnet_signed) / (2.0 * h)

        h_end = DERIVATIVE_STEP * max(1.0, abs(before.parameter), abs(after.parameter))
        lo = before.parameter + math.copysign(h_end, at.parameter - before.parameter)
        hi = after.parameter - math.copysign(h_end, after.parameter - at.parameter)
        if slope(lo) * slope(hi) < 0.0:
            p_star = _brent(slope, lo, hi)
        else:   # no bracket of the slope's sign change: the vertex of the parabola
            ps = np.array([before.parameter, at.parameter, after.parameter])
            c2, c1, _ = np.polyfit(ps - at.parameter, [before.vnet_signed, at.vnet_signed,
                                                        after.vnet_signed], 2)
            p_star = float(at.parameter - c1 / (2.0 * c2))
        cycle = solve(p_star)
        found.append(VnetExtremum(parameter=p_star, vnet=cycle.vnet, vnet_signed=cycle.vnet_signed,
                                  seconds=time.perf_counter() - started))
    return found


def _fold_on_chord(problem, a: BranchPoint, b: BranchPoint) -> float | None:
    """The fold between ``a`` and ``b``: Brent's method on ``dp/ds`` of the point corrected
    (pseudo-arclength) from ``z_a + h t_a``, ``h`` between 0 and ``b``'s projection on
    ``t_a``; None if that does not bracket the sign change."""
    z_a = np.append(np.array(a.initial_state), a.parameter)
    t_a = np.array(a.tangent)
    reach = float(np.dot(np.append(np.array(b.initial_state), b.parameter) - z_a, t_a))
    found: dict[float, float] = {}

    def dp_ds(h: float) -> float:
        if h == 0.0:
            return float(t_a[2])
        corrected = _correct(problem, z_a + h * t_a, t_a)
        if corrected is None:
            raise ContinuationError("the corrector failed while locating a fold")
        z = corrected[0]
        _, monodromy, d_parameter = problem.derivatives(z[:2], float(z[2]), central=True)
        found[h] = float(z[2])
        return float(_tangent(monodromy, d_parameter, t_a)[2])

    try:
        if dp_ds(0.0) * dp_ds(reach) >= 0.0:
            return None
        h = _brent(dp_ds, 0.0, reach)
        dp_ds(h)
    except ContinuationError:
        return None
    return found[h]


def _folds(points: Sequence[BranchPoint], problem=None) -> list[BranchEvent]:
    """Sign changes of ``dp/ds``, located by :func:`_fold_on_chord` (given the ``problem``),
    else at the vertex of the cubic Hermite ``p(s)``."""
    found = []
    for k in range(len(points) - 1):
        a, b = points[k], points[k + 1]
        ta, tb = a.tangent[2], b.tangent[2]
        if ta * tb >= 0.0:
            continue
        h = b.arclength - a.arclength
        # p(s) = Hermite(p_a, p_b, h ta, h tb) on sigma in [0, 1]; dp/dsigma is quadratic
        pa, pb, ma, mb = a.parameter, b.parameter, h * ta, h * tb
        coefficients = [3 * (2 * pa + ma - 2 * pb + mb), 2 * (-3 * pa - 2 * ma + 3 * pb - mb), ma]
        roots = [r.real for r in np.roots(coefficients) if abs(r.imag) < 1e-12 and 0 <= r.real <= 1]
        sigma = roots[0] if roots else ta / (ta - tb)
        p = (pa * (2 * sigma**3 - 3 * sigma**2 + 1) + ma * (sigma**3 - 2 * sigma**2 + sigma)
             + pb * (-2 * sigma**3 + 3 * sigma**2) + mb * (sigma**3 - sigma**2))
        nearer = a if sigma < 0.5 else b
        located = None if problem is None else _fold_on_chord(problem, a, b)
        found.append(BranchEvent(parameter=float(p if located is None else located), index=k,
                                 multipliers=nearer.multipliers))
    return found


def _period_doublings(problem: _Problem, points: Sequence[BranchPoint]) -> list[BranchEvent]:
    """Sign changes of ``det(M + I)`` with a real multiplier near -1, by Brent's method."""
    found = []
    for k in range(len(points) - 1):
        a, b = points[k], points[k + 1]
        if a.det_plus * b.det_plus >= 0.0:
            continue
        if not any(abs(m.imag) < 1e-9 and m.real < 0.0 for m in a.multipliers + b.multipliers):
            continue
        if _monotone(points, k, k + 1):
            solve = _on_branch(problem, a, b)

            def det_plus(p: float) -> float:
                m = np.array(solve(p).monodromy)
                return float(np.linalg.det(m + np.eye(2)))

            p = _brent(det_plus, a.parameter, b.parameter)
        else:
            p = a.parameter + (b.parameter - a.parameter) * a.det_plus / (a.det_plus - b.det_plus)
        nearer = a if abs(p - a.parameter) < abs(p - b.parameter) else b
        found.append(BranchEvent(parameter=p, index=k, multipliers=nearer.multipliers))
    return found


# -----------------------------------------------------------------------------------------
# The continuation
# -----------------------------------------------------------------------------------------


def _checked(parameter: str, start: float, stop: float, amplitude: float | None,
             forcing_frequency: float | None) -> tuple[float, float, float]:
    if parameter not in PARAMETERS:
        raise ContinuationError(f"parameter {parameter!r} is not one of {', '.join(PARAMETERS)}")
    start = validation.finite(start, "from", ContinuationError)
    stop = validation.finite(stop, "to", ContinuationError)
    if start == stop:
        raise ContinuationError(f"from = to = {start!r}: the range of {parameter} is empty")
    if parameter == "amplitude":
        if amplitude is not None:
            raise ContinuationError(f"amplitude {amplitude!r} is given while the amplitude is "
                                    "continued; give the forcing frequency (--omega)")
        if forcing_frequency is None:
            raise ContinuationError("the forcing frequency (--omega) is needed to continue the amplitude")
        fixed = validation.positive(forcing_frequency, "omega", ContinuationError, " rad/s")
    else:
        if forcing_frequency is not None:
            raise ContinuationError(f"omega {forcing_frequency!r} is given while the forcing frequency "
                                    "is continued; give the amplitude (--amplitude)")
        if amplitude is None:
            raise ContinuationError("the amplitude (--amplitude) is needed to continue the forcing frequency")
        fixed = validation.finite(amplitude, "amplitude", ContinuationError)
        start = validation.positive(start, "from", ContinuationError, " rad/s")
        stop = validation.positive(stop, "to", ContinuationError, " rad/s")
    return start, stop, fixed


def continue_limit_cycle(parameter: str, start: float, stop: float, *,
                         amplitude: float | None = None, forcing_frequency: float | None = None,
                         fmu_path: str | Path | None = None, plant: Plant | None = None,
                         tol: float = defaults.SHOOTING_TOLERANCE,
                         samples_per_period: int = defaults.SAMPLES_PER_PERIOD,
                         max_points: int = MAX_BRANCH_POINTS, max_step: float | None = None,
                         xtol: float = ZERO_XTOL) -> Branch:
    """Pseudo-arclength continuation of the limit cycle in ``parameter`` from ``start`` to
    ``stop`` (either direction), see the module notes.

    Args:
        parameter: ``"amplitude"`` (``A`` [N m], give ``forcing_frequency``) or
            ``"forcing_frequency"`` (``Omega`` [rad/s] > 0, give ``amplitude``).
        start, stop: the range of the parameter (distinct, finite).
        amplitude, forcing_frequency: the fixed one.
        fmu_path, plant: the FMU (a :class:`~harness.fmu.plant.Plant` to reuse, or a path).
        tol: the shooting residual ``max|P(x) - x| / max|x|`` at every branch point.
        samples_per_period: samples of each measured period.
        max_points: cap of the branch points.
        max_step: largest arclength step (default ``MAX_STEP |stop - start|``).
        xtol: root tolerance in the parameter of the zeros and events (default 1e-11).

    Returns:
        A :class:`Branch`.  It starts on the cycle reached from rest at ``start``.

    Raises:
        ContinuationError: bad input, or no converged cycle at ``start``.
    """
    start, stop, fixed = _checked(parameter, start, stop, amplitude, forcing_frequency)
    tol = validation.positive(tol, "tol", ContinuationError)
    samples_per_period = validation.integer(samples_per_period, "samples_per_period", ContinuationError, 8,
                                            defaults.MAX_SAMPLES_PER_PERIOD)
    max_points = validation.integer(max_points, "max_points", ContinuationError, 2, MAX_BRANCH_POINTS)
    if max_step is not None:
        max_step = validation.positive(max_step, "max_step", ContinuationError)
    xtol = validation.positive(xtol, "xtol", ContinuationError)
    if plant is None:
        with open_plant(fmu_path) as own:
            return continue_limit_cycle(parameter, start, stop, amplitude=amplitude,
                                        forcing_frequency=forcing_frequency, plant=own, tol=tol,
                                        samples_per_period=samples_per_period, max_points=max_points,
                                        max_step=max_step, xtol=xtol)
    began = time.perf_counter()
    problem = _Problem(plant, parameter, fixed, tol, samples_per_period)
    first = find_limit_cycle(*problem.forcing(start), plant=plant, tol=tol,
                             samples_per_period=samples_per_period, with_hb_error=False)
    problem.periods += first.periods
    if not first.converged:
        raise ContinuationError(f"no converged limit cycle at {parameter} = {start!r} to start from")
    branch = continue_fixed_points(problem, start, stop, first, max_points=max_points,
                                   max_step=max_step, xtol=xtol)
    nan = math.nan
    return dataclasses.replace(branch, amplitude=nan if parameter == "amplitude" else fixed,
                               forcing_frequency=fixed if parameter == "amplitude" else nan,
                               wall_time=time.perf_counter() - began)


def continue_fixed_points(problem, start: float, stop: float, first: LimitCycle, *,
                          max_points: int = MAX_BRANCH_POINTS, max_step: float | None = None,
                          xtol: float = ZERO_XTOL) -> Branch:
    """The pseudo-arclength loop and the location of what lies along the branch, for any
    ``problem`` with the methods of the FMU's (``_Problem``): ``parameter`` (its name),
    ``valid(p)``, ``derivatives(x, p, central) -> (P(x), dP/dx, dP/dp)``,
    ``parameter_derivative(x, p) -> dP/dp``, a ``tol``,
    ``cycle(p, guess) -> LimitCycle`` (Newton at fixed ``p``, with multipliers, monodromy and
    measures) and a ``periods`` counter; ``first`` is the converged orbit at ``start``.
    (:func:`continue_limit_cycle` is this over the FMU's period map; a closed-form map tests
    the fold and period-doubling detectors, which the sleigh's physical range does not reach.)"""
    began = time.perf_counter()
    parameter = problem.parameter
    span = abs(stop - start)
    direction = math.copysign(1.0, stop - start)
    h_max = MAX_STEP * span if max_step is None else min(max_step, MAX_STEP * span)
    h, h_min = min(FIRST_STEP * span, h_max), min(MIN_STEP * span, h_max)

    x = np.array(first.initial_state)
    _, monodromy, d_parameter = problem.derivatives(x, start, central=True)
    t = _tangent(monodromy, d_parameter, np.array([0.0, 0.0, direction]))
    points = [_point(first, start, 0.0, t, 0)]
    z = np.append(x, start)
    s = 0.0
    reached = False
    rejected = 0
    while len(points) < max_points:
        corrected = _correct(problem, z + h * t, t)
        cycle = None
        if corrected is not None:
            z_new, iterations = corrected
            cycle = problem.cycle(float(z_new[2]), z_new[:2])
        elif t[2] != 0.0 and problem.valid(float(z[2] + h * math.copysign(1.0, t[2]))):
            # the corrector failed (e.g. a cycle below the integrator's resolution, where the
            # residual is noise): a natural-parameter step, fixed-p Newton from the last state
            z_new = np.append(z[:2], z[2] + h * math.copysign(1.0, t[2]))
            iterations = MAX_CORRECTOR_ITERATIONS
            cycle = problem.cycle(float(z_new[2]), z_new[:2])
        if cycle is not None and cycle.converged:
            x_new = np.array(cycle.initial_state)
            z_new = np.append(x_new, z_new[2])
            d_parameter = problem.parameter_derivative(x_new, float(z_new[2]))
            t_new = _tangent(np.array(cycle.monodromy), d_parameter, t)
            turn = math.acos(max(-1.0, min(1.0, float(np.dot(t, t_new)))))
        if cycle is None or not cycle.converged or (turn > MAX_TURN and h > h_min):
            rejected += 1
            if h <= h_min or rejected > MAX_REJECTED_STEPS:
                break
            h = max(h_min, SHRINK * h)
            continue
        rejected = 0
        p_new = float(z_new[2])
        if (p_new - stop) * direction >= 0.0:
            # past the end: the last point is solved at p = stop exactly (from the interpolation)
            end = problem.cycle(stop, _guess(points[-1], _point(cycle, p_new, 0.0, t_new, 0), stop))
            if end.converged:
                x_end = np.array(end.initial_state)
                d_parameter = problem.parameter_derivative(x_end, stop)
                t_end = _tangent(np.array(end.monodromy), d_parameter, t)
                s += float(np.linalg.norm(np.append(x_end, stop) - z))
                points.append(_point(end, stop, s, t_end, iterations))
                reached = True
            break
        s += float(np.linalg.norm(z_new - z))
        points.append(_point(cycle, p_new, s, t_new, iterations))
        z, t = z_new, t_new
        if iterations <= FAST_CORRECTOR:
            h = min(h_max, GROW * h)
        elif iterations >= SLOW_CORRECTOR:
            h = max(h_min, SHRINK * h)
    points_tuple = tuple(points)
    zeros = _zeros(problem, points_tuple, xtol)
    extrema = _extrema(problem, points_tuple)
    folds = _folds(points_tuple, problem)
    doublings = _period_doublings(problem, points_tuple)
    return Branch(parameter=parameter, amplitude=math.nan, forcing_frequency=math.nan,
                  start=start, stop=stop, points=points_tuple, vnet_extrema=tuple(extrema),
                  vnet_zeros=tuple(zeros), folds=tuple(folds), period_doublings=tuple(doublings),
                  reached_stop=reached, periods=problem.periods, wall_time=time.perf_counter() - began)


# -----------------------------------------------------------------------------------------
# Output files
# -----------------------------------------------------------------------------------------

#: The files ``sleigh continue --out DIR`` writes.
CSV_NAME, PNG_NAME = "continuation.csv", "continuation.png"
#: The CSV's columns (time-independent: one row per branch point).
CSV_COLUMNS = ("parameter", "u_init", "w_init", "u0", "C_u", "C_w", "vnet", "vnet_signed",
               "multiplier_1_re", "multiplier_1_im", "multiplier_2_re", "multiplier_2_im",
               "max_multiplier", "arclength", "dparameter_ds", "corrector_iterations")


def branch_csv(branch: Branch) -> str:
    """The branch as CSV text, one row per point (columns :data:`CSV_COLUMNS`)."""
    lines = [",".join(CSV_COLUMNS)]
    for q in branch.points:
        mu = list(q.multipliers) + [complex(math.nan, math.nan)] * (2 - len(q.multipliers))
        values = (q.parameter, *q.initial_state, q.u0, q.C_u, q.C_w, q.vnet, q.vnet_signed,
                  mu[0].real, mu[0].imag, mu[1].real, mu[1].imag, q.max_multiplier, q.arclength,
                  q.tangent[2])
        lines.append(",".join(repr(float(v)) for v in values) + f",{q.corrector_iterations}")
    return "\n".join(lines) + "\n"


def refuse_existing_branch(directory: str | Path) -> None:
    """ContinuationError (one line) if ``directory`` is not a folder or already holds
    ``continuation.csv`` or ``continuation.png`` (checked before any work without --overwrite)."""
    from ..scenarios.spec import shown_path

    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise ContinuationError(f"--out {shown_path(out)} exists and is not a folder")
    for path in (out / CSV_NAME, out / PNG_NAME):
        if path.exists() or path.is_symlink():
            raise ContinuationError(f"{shown_path(path)} exists; pass --overwrite to replace it")


def write_branch(branch: Branch, directory: str | Path, *, overwrite: bool = False) -> list[Path]:
    """``DIR/continuation.csv`` and ``DIR/continuation.png``, committed together
    (:func:`harness.fileio.atomic_paths`); refused (ContinuationError) if either exists and
    ``overwrite`` is False."""
    from ..errors import reports_os_errors
    from ..fileio import atomic_paths
    from ..paper.plots import plot_branch

    out = Path(directory)
    paths = [out / CSV_NAME, out / PNG_NAME]
    if not overwrite:
        refuse_existing_branch(out)

    @reports_os_errors
    def write() -> list[Path]:
        out.mkdir(parents=True, exist_ok=True)
        with atomic_paths(paths) as (csv_temporary, png_temporary):
            Path(csv_temporary).write_text(branch_csv(branch))
            plot_branch(branch, Path(png_temporary))
        return paths

    return write()


__all__ += ["write_branch", "refuse_existing_branch", "branch_csv", "CSV_NAME", "PNG_NAME", "CSV_COLUMNS"]
