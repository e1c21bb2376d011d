"""The exact feedforward: the amplitude whose *exact* limit cycle has the target net speed.

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle analysis of
the dissipative Chaplygin sleigh", Section 5 ((12), (16), (23)).  SI units: ``v_net`` [m/s],
``A`` [N m], ``Omega`` [rad/s].

The harmonic balance (:func:`~harness.analysis.feedforward.solve_feedforward`) truncates the
cycle at K harmonics, so the exact net speed (12) at its amplitude misses the target by the
*truncation estimate* ``v_exact(A_HB) - vnet``.  :func:`solve_exact_feedforward` removes it:
starting at the HB amplitude (the smallest ``|A|`` of the requested sign reaching the
target), a secant iteration on ``f(A) = v_exact(A) - vnet`` with ``v_exact`` the net speed
(12) of the limit cycle found by Newton shooting through the FMU
(:func:`~harness.analysis.limit_cycle.find_limit_cycle`), until ``|f| <= tol`` (1e-9 m/s).
The sign of ``A`` is kept (both signs give the same speed).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .. import defaults, validation
from ..errors import FeedforwardError
from ..fmu.plant import Plant, open_plant
from .feedforward import FeedforwardSolution, solve_feedforward
from .limit_cycle import LimitCycle, find_limit_cycle

__all__ = ["ExactFeedforward", "solve_exact_feedforward", "truncation_estimate",
           "truncation_warning"]

#: Secant iterations allowed.
MAX_SECANT_ITERATIONS = 30
#: The iteration goes on until |f| <= STOP_FRACTION * tol (or it stalls), so that the result
#: is well inside ``tol``; it succeeds if the best |f| is <= tol.
STOP_FRACTION = 0.01
#: Relative size of the secant's second starting point.
SECANT_PERTURBATION = 1e-4


@dataclass(frozen=True, eq=False)
class ExactFeedforward:
    """The exact feedforward amplitude and what it was refined from.

    Attributes:
        amplitude: ``A`` [N m] whose exact limit cycle has ``|v_net| = vnet`` to ``tol``.
        vnet: the target [m/s]; vnet_exact: (12) of the exact cycle at ``amplitude`` [m/s].
        hb: the harmonic-balance solution the iteration started from.
        hb_vnet_exact: (12) of the exact cycle at the HB amplitude [m/s].
        truncation_estimate: ``hb_vnet_exact - vnet`` [m/s].
        iterations: secant iterations (limit-cycle solves after the first two).
        cycle: the exact limit cycle at ``amplitude``.
    """

    amplitude: float
    vnet: float
    vnet_exact: float
    hb: FeedforwardSolution
    hb_vnet_exact: float
    iterations: int
    cycle: LimitCycle

    @property
    def truncation_estimate(self) -> float:
        return self.hb_vnet_exact - self.vnet


def _exact_vnet(plant: Plant, amplitude: float, forcing_frequency: float) -> LimitCycle:
    cycle = find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False)
    if not cycle.converged:
        raise FeedforwardError(f"exact feedforward: the limit cycle at A = {amplitude:.10g} N m, "
                               f"Omega = {forcing_frequency:g} rad/s was not found by shooting")
    return cycle


def truncation_estimate(hb: FeedforwardSolution, plant: Plant) -> tuple[float, LimitCycle]:
    """``v_exact(A_HB) - vnet`` [m/s] and the exact cycle at the HB amplitude."""
    cycle = _exact_vnet(plant, hb.amplitude, hb.forcing_frequency)
    return cycle.vnet - hb.vnet, cycle


def truncation_warning(estimate: float, vnet: float, harmonics: int, amplitude: float,
                       hint: str = "") -> str | None:
    """The warning (one line) when the truncation estimate ``v_exact(A_HB) - vnet`` [m/s]
    of the ``harmonics``-harmonic amplitude ``amplitude`` [N m] exceeds
    ``defaults.TRUNCATION_WARNING`` of the target ``vnet`` [m/s]; None when it does not.
    ``hint`` ends the line (how to remove the truncation)."""
    if not abs(estimate) > defaults.TRUNCATION_WARNING * vnet:
        return None
    return (f"harmonic-balance truncation estimate {estimate:+.4g} m/s ({abs(estimate) / vnet:.1%} "
            f"of the target): the exact v_net at the K={harmonics} amplitude {amplitude:.6g} N m "
            f"is {vnet + estimate:.6g} m/s" + (f"; {hint}" if hint else ""))


def solve_exact_feedforward(vnet: float, forcing_frequency: float, *, harmonics: int = defaults.HARMONICS,
                            sign: int = defaults.FEEDFORWARD_SIGN, plant: Plant | None = None,
                            fmu_path: str | Path | None = None,
                            tol: float = defaults.FEEDFORWARD_EXACT_TOLERANCE,
                            max_amplitude: float = defaults.FEEDFORWARD_MAX_AMPLITUDE) -> ExactFeedforward:
    """``A`` such that the exact limit cycle under ``A sin(Omega t)`` has ``|v_net| = vnet``
    (12) to ``tol`` [m/s], refined by secant iteration from the K-harmonic feedforward.

    ``plant`` (reused, its parameters are the model's) or ``fmu_path`` is the FMU shot through;
    the HB solve uses the same parameters.

    Raises:
        FeedforwardError: bad input, an unreachable target, a cycle not found, or no
            convergence of the secant iteration.
    """
    tol = validation.positive(tol, "tol", FeedforwardError, " m/s")
    if plant is None:
        with open_plant(fmu_path) as own:
            return solve_exact_feedforward(vnet, forcing_frequency, harmonics=harmonics, sign=sign,
                                           plant=own, tol=tol, max_amplitude=max_amplitude)
    hb = solve_feedforward(vnet, forcing_frequency, harmonics=harmonics, params=plant.params,
                           sign=sign, max_amplitude=max_amplitude)
    target = hb.vnet
    a0 = hb.amplitude
    c0 = _exact_vnet(plant, a0, forcing_frequency)
    f0 = c0.vnet - target
    hb_vnet = c0.vnet
    best = (abs(f0), a0, c0, 0)
    stop = STOP_FRACTION * tol
    a1 = a0 * (1.0 + SECANT_PERTURBATION)
    c1 = _exact_vnet(plant, a1, forcing_frequency)
    f1 = c1.vnet - target
    for iteration in range(1, MAX_SECANT_ITERATIONS + 1):
        if abs(f1) < best[0]:
            best = (abs(f1), a1, c1, iteration)
        if best[0] <= stop or f1 == f0:
            break
        a2 = a1 - f1 * (a1 - a0) / (f1 - f0)
        if not math.isfinite(a2) or a2 == 0.0 or math.copysign(1.0, a2) != math.copysign(1.0, a0):
            break
        if abs(a2) > max_amplitude:
            break
        a0, f0 = a1, f1
        a1 = a2
        c1 = _exact_vnet(plant, a1, forcing_frequency)
        f1 = c1.vnet - target
    if best[0] <= tol:
        _, amplitude, cycle, count = best
        return ExactFeedforward(amplitude, target, cycle.vnet, hb, hb_vnet, count, cycle)
    raise FeedforwardError(
        f"exact feedforward (vnet={target:g}, Omega={forcing_frequency:g}): the secant iteration "
        f"from the HB amplitude {hb.amplitude:.6g} N m did not reach {tol:g} m/s (best "
        f"|v_net - target| = {best[0]:.2e} at A = {best[1]:.10g})")
