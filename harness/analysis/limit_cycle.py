"""The exact limit cycle of the forced sleigh: Newton shooting through the FMU.

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Sections 3, 5 and 7.  SI units:
``u`` [m/s], ``w`` (omega) [rad/s], ``theta`` [rad], ``x, y`` [m], time [s],
torque amplitude ``A`` [N m], forcing frequency ``Omega`` [rad/s], ``T = 2 pi / Omega``.

Under the torque ``tau = A sin(Omega t)`` (the FMU's built-in forcing) the reduced
dynamics (paper (6)-(7)) of ``(u, w)`` do not depend on ``theta, x, y, phi``, so a
period-``T`` limit cycle is a fixed point of the stroboscopic map::

    P: (u(0), w(0)) -> (u(T), w(T))        (forcing phase 0 at t = 0)

:func:`find_limit_cycle` finds the cycle *reached from rest*:

1. a short transient from ``(u, w) = (0, 0)`` through the FMU, one ``fmi2DoStep``
   per period (the FMU's integrator picks its own internal steps);
2. Newton's method on ``P(x) - x = 0``, the Jacobian ``M - I`` with ``M = dP/dx`` (the
   monodromy matrix) from the FMU's variational equations of (u, w), integrated in the same
   period as ``P(x)`` (the plant's sensitivities; an FMU without them: forward differences,
   2 periods more), with a backtracking line search; the ``M`` of the last state gives the
   multipliers;
3. if Newton stalls or lands on an unstable cycle (one not reached from rest), more
   transient periods and Newton again; after the last fallback the result is marked
   ``converged=False`` and its measures are NaN -- never a guessed value.

With ``guess`` (a converged neighbour's cycle; a sweep's earlier points of the same warm
block, :mod:`harness.sweeps.backends`) the transient is skipped: Newton starts at the guess's
fixed point (linearly extrapolated along the grid line, :func:`extrapolated_guess`), its
Jacobian ``M(x) - I`` at every iterate, the monodromy ``M`` from the FMU's variational
equations of (u, w) integrated in the same period as the map (the plant's sensitivities; one
period an iteration), which at the last iterate also gives the multipliers (today's
finite-difference Newton where the guess has a multiplier within 1e-5 of 1).  Where that
fails or lands on an unstable cycle, the path from rest above; ``periods`` counts both.  The
period map is the FMU's throughout, so the cycle is the same to the shooting tolerance; the
multipliers carry the integrator's error (~3e-10 relative on the monodromy).
Where the shooting kernel is there (:mod:`harness.native.shooting`) the whole warm Newton of
a point is one C call over the FMU's FMI functions; the Python loop is its reference, in the
same scalar IEEE operations, and both give the same bits.

A constant bias torque ``T_b`` (``tau = A sin(Omega t) + T_b``, issue 19's turning orbits)
enters through the FMU's input ``tau`` (added to the built-in forcing inside the FMU; a
constant input is integrated exactly by FMI 2.0 and 3.0 alike).  The reduced dynamics
still do not depend on ``theta, x, y``, so the same shooting finds the orbit; its mean yaw
rate is then non-zero and each period is the same rigid motion of the plane (rotation
``heading_change``, displacement ``displacement``), see :mod:`harness.motion.turning`.

The residual is ``max|P(x) - x| / max|x|``, relative to the state's size at every
amplitude (an absolute residual for small states let the transient from rest at
``A ~ 1e-3`` look converged; issue 9).

The Floquet multipliers are the eigenvalues of ``M`` at the fixed point; for this
planar system Liouville's formula gives the check
``mu_1 mu_2 = det M = exp(-T (c/m + m b u_0 / alpha))``.

Measures of the cycle (from ``samples_per_period`` uniform samples of one period,
each an exact FMU communication point):

* ``u0``: period mean of ``u`` (the paper's ``u_0`` of Section 7, ``u_c*`` of (17));
* ``C_u``, ``C_w``: half the peak-to-peak value over one period (the paper's ``C*`` of
  (17)); the extrema are located on the trigonometric interpolant of the samples;
* ``vnet``: paper (12), ``|displacement over one period| / T``;
* ``vnet_signed``: the displacement over one period projected on the period-mean
  heading, divided by ``T``; it changes sign where the path closes (Section 7,
  Figs. 11-12).  On the half-period-symmetric cycle the lateral drift vanishes, so
  ``|vnet_signed| = vnet``;
* ``hb_error``: paper (17) against the ``K = 1`` harmonic balance of
  :mod:`harness.harmonic_balance`.

``A = 0`` is the rest point ``u = w = 0``, handled exactly: its multipliers are those
of the linearisation, ``exp(-c T / m)`` and ``1``.

Why this module is long: the period map, Newton shooting with its fallbacks, the Floquet
multipliers and the measures of the sampled cycle (u_0, C_u, C_w, v_net) share the same
samples and validation; splitting the measures off would only move private helpers.
"""
from __future__ import annotations

import math
import threading
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np
from numpy.typing import NDArray

from .. import defaults, validation
from ..errors import LimitCycleError, PlantError
from ..fmu.plant import ForcingSpec, Plant, open_plant
from ..native.shooting import shooting_kernel
from ..parameters import SleighParameters

__all__ = [
    "LimitCycleError",
    "LimitCycle",
    "CycleSamples",
    "SteadyPath",
    "find_limit_cycle",
    "sample_cycle",
    "limit_cycle_samples",
    "steady_path",
    "steady_path_pieces",
    "half_peak_to_peak",
    "extrapolated_guess",
]

#: Periods of the transient from rest before Newton starts (the paper's Fig. 11 uses 4 T).
DEFAULT_TRANSIENT_PERIODS = defaults.TRANSIENT_PERIODS
#: Extra brute-force periods tried, in turn, when Newton fails from the previous state.
FALLBACK_TRANSIENT_PERIODS = (28, 224, 1792)
#: Residual target of the shooting, ``max|P(x) - x| / max|x|``.
DEFAULT_TOLERANCE = defaults.SHOOTING_TOLERANCE
#: Uniform samples of one period used for the measures.
DEFAULT_SAMPLES_PER_PERIOD = defaults.SAMPLES_PER_PERIOD
#: Newton iterations per attempt.
MAX_NEWTON_ITERATIONS = 40
#: After reaching the tolerance, keep iterating while the residual still falls by this factor
#: (at most POLISH_ITERATIONS times), so that slow directions (multiplier ~ 1) are also settled.
POLISH_FACTOR = 10.0
POLISH_ITERATIONS = 3
#: Residual below which polishing stops (the FMU's integration noise is ~1e-13).
POLISH_FLOOR = 1e-14
#: Smallest state size of the relative residual (only guards a division by zero).
RESIDUAL_SCALE_FLOOR = 1e-300
#: Finite-difference step of the monodromy matrix, relative to max(1, max|x|).
FD_RELATIVE_STEP = 1e-6
#: Iterations of the warm Newton from a neighbour's cycle before it gives up (and the point
#: falls back to the path from rest).
WARM_NEWTON_ITERATIONS = 12
#: A guess with a multiplier within this of 1 (e.g. A ~ 1e-3) starts today's finite-difference
#: Newton (central differences at tol) from the guess instead of the warm Newton.
WARM_SLOW_MARGIN = 1e-5
#: The warm Newton gives up when a step raises the residual beyond this times its first one.
WARM_DIVERGENCE_FACTOR = 10.0
#: Smallest line-search factor before an attempt is declared stalled.
MIN_LINE_SEARCH_FACTOR = 1.0 / 256.0
#: Largest Newton step, relative to max(1, max|x|) (a trust radius against wild steps).
MAX_STEP_RELATIVE = 2.0
#: A cycle counts as stable (reachable from rest) when max |multiplier| <= 1 + this.
STABILITY_SLACK = 1e-6
#: Zero-padding factor of the trigonometric interpolation that locates the extrema.
INTERPOLATION_FACTOR = 16
#: A sampled signal counts as resolved when its spectrum in the top half of the band is below
#: this fraction of its largest coefficient; otherwise extrema come from the raw samples.
RESOLVED_SPECTRUM_FRACTION = 1e-9


# -----------------------------------------------------------------------------------------
# Results
# -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LimitCycle:
    """The period-``T`` limit cycle reached from rest under ``tau = A sin(Omega t)``.

    Attributes:
        amplitude: ``A`` [N m].
        forcing_frequency: forcing frequency ``Omega`` [rad/s].
        u0: period mean of ``u`` [m/s] (Section 7's ``u_0``, (17)'s ``u_c*``).
        C_u: half peak-to-peak of ``u`` over one period [m/s] ((17)'s ``C_u*``).
        C_w: half peak-to-peak of ``w`` over one period [rad/s] ((17)'s ``C_w*``).
        vnet: paper (12), ``|displacement over one period| / T`` [m/s].
        vnet_signed: displacement over one period projected on the period-mean heading,
            divided by ``T`` [m/s]; negative when the sleigh drifts backwards along its
            mean heading; zero where the path closes (Figs. 11-12).
        mean_heading: period mean of ``theta`` [rad] over the sampled period, which starts
            with ``theta(0) = 0``.
        periods: forcing periods integrated in all (transient, every shooting evaluation and
            the sampled period).
        converged: the shooting residual reached ``tol`` on a stable cycle.  When False the
            measures (``u0`` ... ``hb_error``) are NaN/None, never a guess.
        multipliers: Floquet multipliers, the eigenvalues of the 2x2 monodromy matrix
            (complex; a conjugate pair or two reals).  ``multipliers_json`` gives them as
            ``[[re, im], ...]``.
        max_multiplier: ``max |multiplier|`` (< 1: the cycle attracts).
        residual: final ``max|P(x) - x| / max|x|``.
        initial_state: ``(u, w)`` at forcing phase 0 on the cycle [m/s, rad/s].
        hb_error: paper (17) against the ``K = 1`` harmonic balance; None if HB fails or
            the shooting did not converge.
        newton_iterations: Newton iterations in all attempts.
        monodromy: the 2x2 matrix ``dP/dx`` at ``initial_state`` (row-major nested tuples).
    """

    amplitude: float
    forcing_frequency: float
    u0: float
    C_u: float
    C_w: float
    vnet: float
    vnet_signed: float
    mean_heading: float
    periods: int
    converged: bool
    multipliers: tuple[complex, ...]
    max_multiplier: float
    residual: float
    initial_state: tuple[float, float]
    hb_error: float | None
    newton_iterations: int = 0
    monodromy: tuple[tuple[float, float], tuple[float, float]] = field(
        default=((math.nan, math.nan), (math.nan, math.nan)))
    #: the constant bias torque ``T_b`` [N m] added to ``A sin(Omega t)``.
    bias: float = 0.0
    #: ``theta(T) - theta(0)`` on the cycle [rad] (0 on the half-period-symmetric cycle).
    heading_change: float = math.nan
    #: ``x(T) - x(0)``, ``y(T) - y(0)`` of the centre of mass from ``theta(0) = 0`` [m].
    displacement_x: float = math.nan
    displacement_y: float = math.nan

    @property
    def period(self) -> float:
        """Forcing period ``T = 2 pi / Omega`` [s]."""
        return 2.0 * math.pi / self.forcing_frequency

    @property
    def multipliers_json(self) -> list[list[float]]:
        """The multipliers as ``[[re, im], ...]`` (JSON has no complex numbers)."""
        return [[float(m.real), float(m.imag)] for m in self.multipliers]


@dataclass(frozen=True, eq=False)
class CycleSamples:
    """``N + 1`` uniform samples ``t_j = j T / N``, ``j = 0..N``, of one period (endpoint included).

    Attributes:
        t: time [s].
        u: speed [m/s].
        w: yaw rate [rad/s].
        theta: heading [rad], starting from ``theta = 0`` at ``t = 0``.
        x: position [m], starting from ``x = 0`` at ``t = 0``.
        y: position [m], starting from ``y = 0`` at ``t = 0``.
    """

    t: NDArray[np.float64]
    u: NDArray[np.float64]
    w: NDArray[np.float64]
    theta: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class SteadyPath:
    """A path in the plane [m] with its heading [rad], velocities and times [s]."""

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    theta: NDArray[np.float64]
    u: NDArray[np.float64]
    w: NDArray[np.float64]


# -----------------------------------------------------------------------------------------
# Input checks
# -----------------------------------------------------------------------------------------


def _checked_amplitude(amplitude: float) -> float:
    return validation.finite(amplitude, "amplitude", LimitCycleError)


def _checked_omega(forcing_frequency: float) -> float:
    return validation.positive(forcing_frequency, "omega", LimitCycleError, " rad/s")


#: Caps of the counts (harness.defaults, derived from memory and time there).
_COUNT_CAPS = {"transient_periods": defaults.MAX_TRANSIENT_PERIODS,
               "samples_per_period": defaults.MAX_SAMPLES_PER_PERIOD,
               "periods": defaults.MAX_PATH_PERIODS, "settle_periods": defaults.MAX_TRANSIENT_PERIODS}


def _checked_count(value: int, name: str, minimum: int) -> int:
    return validation.integer(value, name, LimitCycleError, minimum, _COUNT_CAPS.get(name))


# -----------------------------------------------------------------------------------------
# The stroboscopic map through the FMU
# -----------------------------------------------------------------------------------------


class _PeriodMap:
    """``P(u, w)``: one forcing period through the FMU, counting the periods integrated."""

    def __init__(self, plant: Plant, amplitude: float, forcing_frequency: float,
                 bias: float = 0.0) -> None:
        self.plant = plant
        self.forcing = ForcingSpec(amplitude=amplitude, frequency=forcing_frequency, phase=0.0)
        self.period = 2.0 * math.pi / forcing_frequency
        self.bias = float(bias)
        self.periods = 0
        # The shooting kernel (C, one call per period map; harness.native.shooting) where it
        # is there, for the built-in forcing alone; else the same FMI calls from Python.
        self.kernel = shooting_kernel(plant) if self.bias == 0.0 else None
        self._template = None if self.kernel is None else self.kernel.template(self.forcing)

    def _advance(self) -> None:
        """One period with the input ``tau = bias`` (held constant: exact in both FMI versions)."""
        if self.bias == 0.0:
            self.plant.advance(self.period)
        else:
            self.plant.step(self.period, self.bias, 0.0, 0.0)

    def __call__(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(u(T), w(T))`` from ``(u(0), w(0)) = state``; NaN if the FMU fails."""
        self.periods += 1
        if self.kernel is not None:
            images, _ = self.kernel.period_maps(self._template, state, self.period)
            return images[0]
        try:
            self.plant.reset(initial_state=(float(state[0]), float(state[1])),
                             forcing=self.forcing, start_time=0.0)
            self._advance()
        except PlantError:
            return np.full(2, math.nan)
        return self.plant.state()[:2]

    def with_monodromy(self, state: NDArray[np.float64]
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(P(state), dP/dx at state)``: the monodromy from the FMU's variational equations
        of (u, w), integrated in the same period as the map (the plant's sensitivities), else
        (an FMU without them) by forward differences (2 periods more); NaN if the FMU fails."""
        if not self.plant.has_sensitivities:
            image = self(state)
            return image, self.forward_monodromy(state, image)
        self.periods += 1
        if self.kernel is not None:
            return self.kernel.map_with_monodromy(self._template, state, self.period)
        try:
            self.plant.reset(initial_state=(float(state[0]), float(state[1])),
                             forcing=self.forcing, start_time=0.0, sensitivities=True)
            self._advance()
        except PlantError:
            return np.full(2, math.nan), np.full((2, 2), math.nan)
        return self.plant.state()[:2], self.plant.sensitivities()

    def from_rest(self, periods: int) -> NDArray[np.float64]:
        """``(u, w)`` after ``periods`` periods from rest, one doStep per period."""
        return self.settle(np.zeros(2), periods)

    def settle(self, state: NDArray[np.float64], periods: int) -> NDArray[np.float64]:
        """``(u, w)`` after ``periods`` periods from ``state`` (brute-force settling)."""
        if self.kernel is not None:
            images, completed = self.kernel.period_maps(self._template, state, self.period, periods,
                                                        strict_start=True)
            self.periods += completed[0]
            return images[0]
        self.plant.reset(initial_state=(float(state[0]), float(state[1])), forcing=self.forcing,
                         start_time=0.0)
        return self.iterate_running(periods)

    def _images(self, states: list[NDArray[np.float64]]) -> list[NDArray[np.float64]]:
        """``P`` of each of ``states`` (one kernel call for all of them where there is one)."""
        if self.kernel is None:
            return [self(x) for x in states]
        self.periods += len(states)
        images, _ = self.kernel.period_maps(self._template, np.array(states), self.period)
        return list(images)

    def iterate_running(self, periods: int) -> NDArray[np.float64]:
        """Continue the running simulation by ``periods`` periods (brute-force settling)."""
        try:
            for _ in range(periods):
                self._advance()
                self.periods += 1
        except PlantError:
            return np.full(2, math.nan)
        return self.plant.state()[:2]

    def monodromy(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        """``dP/dx`` at ``state`` by central differences (4 periods)."""
        step = FD_RELATIVE_STEP * max(1.0, float(np.max(np.abs(state))))
        jacobian = np.empty((2, 2))
        deltas = [np.array([step, 0.0]), np.array([0.0, step])]
        images = self._images([x for delta in deltas for x in (state + delta, state - delta)])
        for j in range(2):
            jacobian[:, j] = (images[2 * j] - images[2 * j + 1]) / (2.0 * step)
        return jacobian

    def forward_monodromy(self, state: NDArray[np.float64],
                          image: NDArray[np.float64]) -> NDArray[np.float64]:
        """``dP/dx`` at ``state`` by forward differences from ``image = P(state)`` (2 periods):
        first-order accurate, enough for Newton's steps far from the fixed point."""
        step = FD_RELATIVE_STEP * max(1.0, float(np.max(np.abs(state))))
        jacobian = np.empty((2, 2))
        images = self._images([state + np.array([step, 0.0]), state + np.array([0.0, step])])
        for j in range(2):
            jacobian[:, j] = (images[j] - image) / step
        return jacobian


def _scaled_residual(state: NDArray[np.float64], image: NDArray[np.float64]) -> float:
    """``max|P(x) - x| / max|x|``, relative to the state's size; unchanged for ``max|x| >= 1``.

    It was ``/ max(1, max|x|)``: at small amplitudes (A ~ 1e-4 .. 1e-2, |x| ~ 1e-5, one
    multiplier ~ 1) the transient from rest already had an absolute residual ~ 1e-13, below
    ``tol``, while still far from the cycle; Newton's first step then raised the residual,
    the polishing stopped there, and the point was reported as not converged.
    """
    s0, s1, i0, i1 = float(state[0]), float(state[1]), float(image[0]), float(image[1])
    if not (math.isfinite(i0) and math.isfinite(i1) and math.isfinite(s0) and math.isfinite(s1)):
        return math.inf
    # Scalar arithmetic (the same IEEE operations as numpy's max/abs, without its overhead).
    return max(abs(i0 - s0), abs(i1 - s1)) / max(RESIDUAL_SCALE_FLOOR, max(abs(s0), abs(s1)))


def _below_resolution(period_map: _PeriodMap, state: NDArray[np.float64],
                      image: NDArray[np.float64]) -> bool:
    """Whether the cycle lies below the integrator's absolute tolerance ``abs_tol``: its
    forced scale ``|A| / (alpha Omega)`` (the yaw-rate response), its state and the state's
    image all ``<= abs_tol`` (e.g. Omega = 1e300, or A = 1e-300).  The FMU resolves
    nothing there -- a relative residual is integration noise -- so the cycle is the rest
    point to within that tolerance and counts as converged.  Any cycle the FMU resolves
    (``|A| / (alpha Omega) > abs_tol``) is shot to the relative ``tol``."""
    tolerances = getattr(period_map.plant, "tolerances", None)
    params = getattr(period_map.plant, "params", None)
    if tolerances is None or params is None:
        return False
    s0, s1, i0, i1 = float(state[0]), float(state[1]), float(image[0]), float(image[1])
    if not (math.isfinite(i0) and math.isfinite(i1) and math.isfinite(s0) and math.isfinite(s1)):
        return False
    limit = float(tolerances.abs_tol)
    forced = (max(abs(period_map.forcing.amplitude), abs(period_map.bias))
              / (float(params.alpha) * period_map.forcing.frequency))
    return forced <= limit and max(abs(s0), abs(s1)) <= limit and max(abs(i0), abs(i1)) <= limit


@dataclass(frozen=True)
class _NewtonOutcome:
    state: NDArray[np.float64]
    residual: float
    reached_tol: bool
    iterations: int
    #: The monodromy at ``state`` from its own period map (or None).
    at_state: NDArray[np.float64] | None = None

    def monodromy(self, period_map: "_PeriodMap") -> NDArray[np.float64]:
        """The monodromy at ``state``: the one of its period map where finite, else central
        differences (4 periods)."""
        if self.at_state is not None and np.all(np.isfinite(self.at_state)):
            return self.at_state
        return period_map.monodromy(self.state)


def _polished(residual: float, trial_residual: float, tol: float, polish: int) -> tuple[int, bool]:
    """After a step accepted from ``residual`` to ``trial_residual``: the count of polishing
    steps (steps from a state already at ``tol``) and whether polishing stops there (the
    step improved a converged residual by less than ``POLISH_FACTOR``).  Both Newton loops."""
    if residual > tol:
        return polish, False
    improvement = residual / trial_residual if trial_residual > 0 else math.inf
    return polish + 1, improvement < POLISH_FACTOR


def _newton(period_map: _PeriodMap, start: NDArray[np.float64], tol: float) -> _NewtonOutcome:
    """Damped Newton on ``P(x) - x = 0`` from ``start``; polishes past ``tol`` while it pays.
    Its Jacobian is ``M(x) - I``, the monodromy from the same period as ``P(x)``
    (:meth:`_PeriodMap.with_monodromy`), which at the last state also serves the
    multipliers."""
    state = np.array(start, dtype=float)
    image, monodromy = period_map.with_monodromy(state)
    residual = _scaled_residual(state, image)
    iterations = 0
    polish = 0
    while iterations < MAX_NEWTON_ITERATIONS and math.isfinite(residual):
        if _below_resolution(period_map, state, image):
            break  # nothing the integrator resolves is left to solve for
        if residual <= tol:
            if polish >= POLISH_ITERATIONS or residual <= POLISH_FLOOR:
                break
        if not np.all(np.isfinite(monodromy)):
            break
        jacobian = monodromy - np.eye(2)
        try:
            step = np.linalg.solve(jacobian, state - image)
        except np.linalg.LinAlgError:
            step = np.linalg.lstsq(jacobian, state - image, rcond=None)[0]
        scale = max(1.0, float(np.max(np.abs(state))))
        length = float(np.max(np.abs(step)))
        if not math.isfinite(length):
            break
        if length > MAX_STEP_RELATIVE * scale:
            step *= MAX_STEP_RELATIVE * scale / length
        iterations += 1
        factor = 1.0
        accepted = False
        while factor >= MIN_LINE_SEARCH_FACTOR:
            trial = state + factor * step
            trial_image, trial_monodromy = period_map.with_monodromy(trial)
            trial_residual = _scaled_residual(trial, trial_image)
            if trial_residual < (1.0 - 1e-4 * factor) * residual:
                accepted = True
                break
            factor *= 0.5
        if not accepted:
            break
        polish, settled = _polished(residual, trial_residual, tol, polish)
        state, image, residual, monodromy = trial, trial_image, trial_residual, trial_monodromy
        if settled:
            break
    reached = residual <= tol or _below_resolution(period_map, state, image)
    return _NewtonOutcome(state=state, residual=residual, reached_tol=reached,
                          iterations=iterations, at_state=monodromy)


# -----------------------------------------------------------------------------------------
# Measures on one sampled period
# -----------------------------------------------------------------------------------------


def _trig_interpolate(samples: NDArray[np.float64], factor: int) -> list[NDArray[np.float64] | None]:
    """Per row of ``samples`` (``(k, n)``: ``k`` signals of ``n`` uniform samples), the samples
    of its trigonometric interpolant ``factor`` times denser (None where unresolved).  The
    rows share one ``rfft`` and one ``irfft`` call (a sweep point measures ``u`` and ``w``
    together: half the FFT calls, the same numbers as one call a row)."""
    rows, n = samples.shape
    spectrum = np.fft.rfft(samples, axis=1)
    magnitude = np.abs(spectrum[:, 1:])
    width = magnitude.shape[1]
    dense: list[NDArray[np.float64] | None] = [None] * rows
    transform = []
    peaks = magnitude.max(axis=1) if width else np.zeros(rows)
    tops = magnitude[:, width // 2:].max(axis=1) if width else np.zeros(rows)
    for r in range(rows):
        peak = float(peaks[r])
        if peak == 0.0:
            dense[r] = np.full(n * factor, float(samples[r, 0]))
        elif not float(tops[r]) > RESOLVED_SPECTRUM_FRACTION * peak:
            transform.append(r)
    if transform:
        chosen = spectrum[transform]
        if n % 2 == 0:
            chosen[:, -1] *= 0.5  # split the Nyquist term between +- frequencies
        values = np.fft.irfft(chosen, n=n * factor, axis=1) * factor
        for row, r in zip(values, transform):
            dense[r] = row
    return dense


def _parabolic_extremum(values: NDArray[np.float64], index: int) -> float:
    """Vertex of the parabola through the periodic samples ``index - 1, index, index + 1``."""
    n = values.size
    left, centre, right = values[(index - 1) % n], values[index], values[(index + 1) % n]
    curvature = left - 2.0 * centre + right
    if curvature == 0.0:
        return float(centre)
    offset = 0.5 * (left - right) / curvature
    if abs(offset) > 1.0:
        return float(centre)
    return float(centre - 0.25 * (left - right) * offset)


def _half_peaks_to_peaks(signals: NDArray[np.float64]) -> list[float]:
    """:func:`half_peak_to_peak` of each row of ``signals`` (``(k, n)``, ``n >= 3``)."""
    out = []
    for values, dense in zip(signals, _trig_interpolate(signals, INTERPOLATION_FACTOR)):
        grid = values if dense is None else dense
        high = max(_parabolic_extremum(grid, int(np.argmax(grid))), float(np.max(values)))
        low = min(_parabolic_extremum(grid, int(np.argmin(grid))), float(np.min(values)))
        out.append(0.5 * (high - low))
    return out


def half_peak_to_peak(periodic_samples: Sequence[float]) -> float:
    """``(max - min) / 2`` of a smooth periodic signal from ``N`` uniform samples of one period.

    The extrema are located on the trigonometric interpolant (``16 N`` points plus a
    parabolic vertex), which is spectrally accurate when the samples resolve the signal;
    otherwise on the samples themselves (parabolic vertex).  Units: those of the samples.
    """
    values = np.asarray(periodic_samples, dtype=float).ravel()
    if values.size < 3:
        raise LimitCycleError(f"need at least 3 samples per period, got {values.size}")
    return _half_peaks_to_peaks(values[None, :])[0]


def sample_cycle(plant: Plant, amplitude: float, forcing_frequency: float, initial_state: Sequence[float],
                 samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
                 periods: int = 1, bias: float = 0.0) -> CycleSamples:
    """Samples of ``periods`` periods from ``(u, w) = initial_state`` at forcing phase 0.

    ``samples_per_period`` uniform communication points per period (each an exact FMU
    point), endpoint included; ``theta = x = y = 0`` at ``t = 0``; ``bias`` [N m] the
    constant input torque added to ``A sin(Omega t)``.
    """
    amplitude = _checked_amplitude(amplitude)
    forcing_frequency = _checked_omega(forcing_frequency)
    n = _checked_count(samples_per_period, "samples_per_period", 3)
    periods = _checked_count(periods, "periods", 1)
    period = 2.0 * math.pi / forcing_frequency
    total = n * periods
    times = np.arange(total + 1, dtype=float) * (period / n)
    bias = validation.finite(bias, "bias", LimitCycleError)
    forcing = ForcingSpec(amplitude=amplitude, frequency=forcing_frequency, phase=0.0)
    kernel = shooting_kernel(plant) if bias == 0.0 else None
    if kernel is not None:  # the same FMI calls as reset + sample below, in one C call
        states = kernel.sample(kernel.template(forcing), initial_state, times)
        return CycleSamples(t=times, u=states[:, 0], w=states[:, 1], theta=states[:, 2],
                            x=states[:, 3], y=states[:, 4])
    plant.reset(initial_state=(float(initial_state[0]), float(initial_state[1])),
                forcing=forcing, start_time=0.0)
    if bias == 0.0:
        states = plant.sample(times, outputs=False)
    else:   # the first step sets tau = bias, which later doSteps keep
        first = plant.state()
        plant.step(float(times[1]) - plant.time, bias, 0.0, 0.0)
        states = np.vstack([first, plant.sample(times[1:], outputs=False)])
    return CycleSamples(t=times, u=states[:, 0], w=states[:, 1], theta=states[:, 2],
                        x=states[:, 3], y=states[:, 4])


@dataclass(frozen=True)
class _Measures:
    u0: float
    C_u: float
    C_w: float
    vnet: float
    vnet_signed: float
    mean_heading: float
    heading_change: float
    displacement_x: float
    displacement_y: float


def _measure(samples: CycleSamples, period: float) -> _Measures:
    """u_0, C*, v_net (12) and the signed v_net from one sampled period."""
    u, w, theta = samples.u[:-1], samples.w[:-1], samples.theta
    n = u.size
    # Trapezoid rule over [0, T] (spectrally accurate for periodic integrands; theta may
    # carry a linear drift on a cycle whose w has a non-zero mean).
    mean_heading = float((np.sum(theta[1:-1]) + 0.5 * (theta[0] + theta[-1])) / n)
    dx = float(samples.x[-1] - samples.x[0])
    dy = float(samples.y[-1] - samples.y[0])
    c_u, c_w = _half_peaks_to_peaks(np.vstack([u, w]))
    return _measures_of(float(np.mean(u)), c_u, c_w, mean_heading, dx, dy,
                        float(theta[-1] - theta[0]), period=period)


def _measures_of(u0: float, c_u: float, c_w: float, mean_heading: float, dx: float, dy: float,
                 heading_change: float, *, period: float) -> _Measures:
    """The measures from a sampled period's u_0, C*, period-mean heading and displacements
    (:func:`_measure`'s, or the shooting kernel's ``sleigh_cycle_measures``, in that order):
    v_net (12) and the signed v_net along the mean heading."""
    return _Measures(
        u0=u0, C_u=c_u, C_w=c_w,
        vnet=math.hypot(dx, dy) / period,
        vnet_signed=(dx * math.cos(mean_heading) + dy * math.sin(mean_heading)) / period,
        mean_heading=mean_heading, heading_change=heading_change,
        displacement_x=dx, displacement_y=dy,
    )


_ZERO_MEASURES = _Measures(u0=0.0, C_u=0.0, C_w=0.0, vnet=0.0, vnet_signed=0.0, mean_heading=0.0,
                           heading_change=0.0, displacement_x=0.0, displacement_y=0.0)
_NAN_MEASURES = _Measures(*(math.nan,) * 9)


def _hb_error(amplitude: float, forcing_frequency: float, params: SleighParameters,
              measures: _Measures) -> float | None:
    """Paper (17) with the K = 1 harmonic balance; None if the HB solver fails."""
    from .harmonic_balance import (HarmonicBalanceError, LimitCycleMeasures, measures_error,
                                   solve_harmonic_balance)

    try:
        solution = solve_harmonic_balance(amplitude, forcing_frequency, harmonics=1, params=params)
    except HarmonicBalanceError:
        return None
    return measures_error(solution, LimitCycleMeasures(u_mean=measures.u0, u_amplitude=measures.C_u,
                                                       w_amplitude=measures.C_w))


# -----------------------------------------------------------------------------------------
# The limit cycle
# -----------------------------------------------------------------------------------------


def _multipliers(monodromy: NDArray[np.float64]) -> tuple[complex, ...]:
    """The eigenvalues of the 2x2 ``monodromy``, largest modulus first: the roots of
    ``mu^2 - tr M mu + det M``, the discriminant as ``((a - d) / 2)^2 + b c`` (no cancellation
    of ``tr^2 / 4`` against ``det``), the smaller real root as ``det / larger`` (NaN entries:
    NaN multipliers, which no stability test passes)."""
    rows = monodromy.tolist() if isinstance(monodromy, np.ndarray) else monodromy
    (a, b), (c, d) = ((float(v) for v in row) for row in rows)
    half_trace = 0.5 * (a + d)
    discriminant = 0.25 * (a - d) * (a - d) + b * c
    if discriminant >= 0.0:
        root = math.sqrt(discriminant)
        larger = half_trace + math.copysign(root, half_trace)
        smaller = (a * d - b * c) / larger if larger != 0.0 else half_trace - root
        values = (complex(larger, 0.0), complex(smaller, 0.0))
    elif discriminant < 0.0:
        root = math.sqrt(-discriminant)
        values = (complex(half_trace, root), complex(half_trace, -root))
    else:
        values = (complex(math.nan, math.nan),) * 2
    ordered = sorted(values, key=lambda z: (-abs(z), -z.real, -z.imag))
    return tuple(ordered)


def _rest_point(amplitude: float, forcing_frequency: float, params: SleighParameters,
                with_hb_error: bool) -> LimitCycle:
    """A = 0: the rest point u = w = 0, exactly, with the linearisation's multipliers."""
    period = 2.0 * math.pi / forcing_frequency
    decay = math.exp(-params.damping / params.mass * period)
    monodromy = ((decay, 0.0), (0.0, 1.0))
    hb = _hb_error(amplitude, forcing_frequency, params, _ZERO_MEASURES) if with_hb_error else None
    return LimitCycle(amplitude=amplitude, forcing_frequency=forcing_frequency, **asdict(_ZERO_MEASURES), periods=0,
                      converged=True,
                      multipliers=(complex(1.0, 0.0), complex(decay, 0.0)), max_multiplier=1.0,
                      residual=0.0, initial_state=(0.0, 0.0), hb_error=hb, newton_iterations=0,
                      monodromy=monodromy)


def _converged_cycle(period_map: _PeriodMap, outcome: _NewtonOutcome, monodromy: NDArray[np.float64],
                     iterations: int, *, samples_per_period: int, with_hb_error: bool,
                     multipliers: tuple[complex, ...] | None = None) -> LimitCycle:
    """The converged, stable cycle of ``outcome``: one sampled period and its measures
    (``multipliers``: those of ``monodromy`` when the caller has them already)."""
    plant, forcing, bias = period_map.plant, period_map.forcing, period_map.bias
    amplitude, forcing_frequency = forcing.amplitude, forcing.frequency
    if multipliers is None:
        multipliers = _multipliers(monodromy)
    largest = max(abs(m) for m in multipliers)
    measures = None
    if period_map.kernel is not None:  # sample_cycle's kernel call, its checks and template done
        times = np.arange(samples_per_period + 1, dtype=float) * (period_map.period / samples_per_period)
        # The sampled period and its measures in one C call (samples_per_period a power of
        # two), else the samples from C and the measures in numpy.
        values = period_map.kernel.measured_period(period_map._template, outcome.state, times,
                                                   INTERPOLATION_FACTOR, RESOLVED_SPECTRUM_FRACTION)
        if values is not None:
            measures = _measures_of(*values.tolist(), period=period_map.period)
        else:
            states = period_map.kernel.sample(period_map._template, outcome.state, times)
            samples = CycleSamples(t=times, u=states[:, 0], w=states[:, 1], theta=states[:, 2],
                                   x=states[:, 3], y=states[:, 4])
    else:
        samples = sample_cycle(plant, amplitude, forcing_frequency, outcome.state, samples_per_period,
                               bias=bias)
    period_map.periods += 1
    if measures is None:
        measures = _measure(samples, period_map.period)
    hb = (_hb_error(amplitude, forcing_frequency, plant.params, measures)
          if with_hb_error and bias == 0.0 else None)
    return LimitCycle(
        amplitude=amplitude, forcing_frequency=forcing_frequency, **vars(measures), periods=period_map.periods,
        converged=True, multipliers=multipliers, max_multiplier=float(largest),
        residual=outcome.residual,
        initial_state=(float(outcome.state[0]), float(outcome.state[1])),
        hb_error=hb, newton_iterations=iterations,
        monodromy=tuple(tuple(row) for row in np.asarray(monodromy, dtype=float).tolist()),
        bias=bias)


def _usable_guess(guess: LimitCycle | None, bias: float) -> bool:
    """Whether ``guess`` (a neighbour's cycle) can start a warm Newton: converged, off the
    rest point (whose multiplier 1 makes ``M - I`` singular), with a finite monodromy and
    the same bias."""
    if guess is None or not guess.converged or guess.bias != bias:
        return False
    if guess.initial_state == (0.0, 0.0):
        return False
    return (all(math.isfinite(float(v)) for row in guess.monodromy for v in row)
            and all(math.isfinite(float(v)) for v in guess.initial_state))


def _python_max_abs(a: float, b: float) -> float:
    """``np.max(np.abs([a, b]))`` (NaN when either is), in scalar arithmetic."""
    x, y = abs(a), abs(b)
    if x != x or y != y:
        return math.nan
    return x if x >= y else y


def _solve2(j: list[float], b0: float, b1: float) -> tuple[float, float] | None:
    """``j x = b`` for the row-major 2x2 ``j`` (Gaussian elimination, partial pivoting), in
    scalar IEEE arithmetic (as the kernel's ``solve2``); None when a pivot is exactly 0."""
    a00, a01, a10, a11 = j
    if abs(a10) > abs(a00):
        a00, a01, a10, a11, b0, b1 = a10, a11, a00, a01, b1, b0
    if a00 == 0.0:
        return None
    ell = a10 / a00
    u11 = a11 - ell * a01
    if u11 == 0.0:
        return None
    x1 = (b1 - ell * b0) / u11
    return (b0 - a01 * x1) / a00, x1


#: The kernel's settings structure per thread (a sweep's Dask worker runs points in threads,
#: and the kernel call releases the GIL) and set of constants; its per-point fields are set
#: at each call.
_WARM_SETTINGS = threading.local()


def _warm_settings(period_map: _PeriodMap, tol: float):
    """The kernel's SleighWarmSettings: this module's constants and the resolution test."""
    tolerances = getattr(period_map.plant, "tolerances", None)
    params = getattr(period_map.plant, "params", None)
    check = tolerances is not None and params is not None
    forced = (max(abs(period_map.forcing.amplitude), abs(period_map.bias))
              / (float(params.alpha) * period_map.forcing.frequency)) if check else math.nan
    constants = (POLISH_FLOOR, POLISH_FACTOR, WARM_DIVERGENCE_FACTOR, MAX_STEP_RELATIVE,
                 RESIDUAL_SCALE_FLOOR, WARM_NEWTON_ITERATIONS, POLISH_ITERATIONS)
    made = _WARM_SETTINGS.__dict__
    settings = made.get(constants)
    if settings is None:  # made once (a ctypes structure of 13 fields costs a sweep point ~2 %)
        from ..native.shooting import WarmSettings

        settings = made[constants] = WarmSettings(
            polish_floor=POLISH_FLOOR,
            polish_factor=POLISH_FACTOR, divergence_factor=WARM_DIVERGENCE_FACTOR,
            max_step_relative=MAX_STEP_RELATIVE,
            residual_scale_floor=RESIDUAL_SCALE_FLOOR, max_iterations=WARM_NEWTON_ITERATIONS,
            polish_iterations=POLISH_ITERATIONS)
    settings.tol = tol
    settings.resolution_limit = float(tolerances.abs_tol) if check else math.nan
    settings.forced_scale = forced
    settings.check_resolution = 1 if check else 0
    return settings


def _warm_newton(period_map: _PeriodMap, guess: LimitCycle, tol: float
                 ) -> tuple[_NewtonOutcome, NDArray[np.float64], NDArray[np.float64] | None]:
    """Newton on ``P(x) - x`` from a neighbour's fixed point, from the first iterate.

    Each period map gives the monodromy at its start too (the FMU's variational equations,
    :meth:`_PeriodMap.with_monodromy`): Newton's Jacobian is ``M(x) - I`` at every iterate,
    one period an iteration, and the monodromy at the last state serves the multipliers.  A
    step may raise the residual but not beyond ``WARM_DIVERGENCE_FACTOR`` times the first
    one.  It stops when the residual is at ``tol`` and Newton's next correction (the state's
    error) is at ``tol`` relative too; a polishing step that does not lower the residual is
    not taken.  A step beyond the divergence bound, or ``WARM_NEWTON_ITERATIONS`` steps, end
    the attempt (the caller falls back to the path from rest).  Returns the outcome, ``P`` of
    its state and the monodromy at its state (None if not finite).

    Where the shooting kernel is there (and the FMU has sensitivities) the whole loop is one
    C call (``sleigh_shooting_warm_newton``); this is its reference, operation for operation
    in scalar IEEE arithmetic (2x2 Gaussian elimination, no fused multiply-add), so both give
    the same bits (tests/test_sweep_kernel.py).
    """
    kernel = period_map.kernel
    if kernel is not None and kernel.has_sensitivities:
        result = kernel.warm_newton(period_map._template, period_map.period,
                                    np.array(guess.initial_state, dtype=float),
                                    _warm_settings(period_map, tol))
        period_map.periods += int(result.periods)
        outcome = _NewtonOutcome(state=np.array(result.state[:], dtype=float),
                                 residual=float(result.residual),
                                 reached_tol=bool(result.reached_tol),
                                 iterations=int(result.iterations))
        monodromy = (np.array(result.monodromy[:], dtype=float).reshape(2, 2)
                     if result.has_monodromy else None)
        return outcome, np.array(result.image[:], dtype=float), monodromy
    s0, s1 = (float(v) for v in guess.initial_state)
    image, m = period_map.with_monodromy(np.array([s0, s1]))
    i0, i1 = float(image[0]), float(image[1])
    residual = _scaled_residual((s0, s1), (i0, i1))
    start_residual = residual
    iterations = polish = 0
    while iterations < WARM_NEWTON_ITERATIONS and math.isfinite(residual):
        if _below_resolution(period_map, (s0, s1), (i0, i1)):
            break
        if not np.all(np.isfinite(m)):
            break
        # Newton's Jacobian: the monodromy at s from the same period as P(s), minus I
        j = [float(m[0, 0]) - 1.0, float(m[0, 1]) - 0.0, float(m[1, 0]) - 0.0, float(m[1, 1]) - 1.0]
        if residual <= tol and (polish >= POLISH_ITERATIONS or residual <= POLISH_FLOOR):
            break
        d0, d1 = i0 - s0, i1 - s1
        step = _solve2(j, -d0, -d1)
        if step is None:
            break
        scale = max(1.0, _python_max_abs(s0, s1))
        length = _python_max_abs(step[0], step[1])
        if residual <= tol and length <= tol * max(RESIDUAL_SCALE_FLOOR, _python_max_abs(s0, s1)):
            break  # the state's own error (Newton's next correction) is below tol too
        if not math.isfinite(length) or length > MAX_STEP_RELATIVE * scale:
            break
        iterations += 1
        t0, t1 = s0 + step[0], s1 + step[1]
        trial_image, trial_m = period_map.with_monodromy(np.array([t0, t1]))
        ti0, ti1 = float(trial_image[0]), float(trial_image[1])
        trial_residual = _scaled_residual((t0, t1), (ti0, ti1))
        if not trial_residual < WARM_DIVERGENCE_FACTOR * start_residual:
            break  # diverging: leave it to the path from rest
        if residual <= tol and not trial_residual < residual:
            break  # polishing that does not pay: keep the converged state
        polish, settled = _polished(residual, trial_residual, tol, polish)
        s0, s1, i0, i1, m, residual = t0, t1, ti0, ti1, trial_m, trial_residual
        if settled:
            break
    reached = residual <= tol or _below_resolution(period_map, (s0, s1), (i0, i1))
    return (_NewtonOutcome(state=np.array([s0, s1]), residual=residual, reached_tol=reached,
                           iterations=iterations), np.array([i0, i1]),
            np.array(m, dtype=float) if np.all(np.isfinite(m)) else None)


def extrapolated_guess(nearest: LimitCycle, second: LimitCycle | None, amplitude: float,
                       forcing_frequency: float) -> LimitCycle:
    """A guess at ``(A, Omega)`` from the converged cycles of its nearest grid neighbour and,
    when ``second`` lies on the same grid line (the same ``A`` or the same ``Omega``), the
    linear extrapolation (secant predictor) of their fixed points and monodromies along that
    line; else ``nearest`` itself."""
    if second is None or not (nearest.converged and second.converged):
        return nearest
    if nearest.amplitude == amplitude == second.amplitude:
        p, p1, p2 = forcing_frequency, nearest.forcing_frequency, second.forcing_frequency
    elif nearest.forcing_frequency == forcing_frequency == second.forcing_frequency:
        p, p1, p2 = amplitude, nearest.amplitude, second.amplitude
    else:
        return nearest
    if p1 == p2 or second.initial_state == (0.0, 0.0):
        return nearest
    weight = (p - p1) / (p1 - p2)
    # x1 + weight (x1 - x2) per entry, in scalar IEEE arithmetic (numpy's float64 bits)
    state = tuple(float(a) + weight * (float(a) - float(b))
                  for a, b in zip(nearest.initial_state, second.initial_state))
    monodromy = tuple(tuple(float(a) + weight * (float(a) - float(b)) for a, b in zip(r1, r2))
                      for r1, r2 in zip(nearest.monodromy, second.monodromy))
    if not (all(math.isfinite(v) for v in state)
            and all(math.isfinite(v) for row in monodromy for v in row)):
        return nearest
    return replace(nearest, initial_state=state, monodromy=monodromy)


def _solve_warm(plant: Plant, amplitude: float, forcing_frequency: float, guess: LimitCycle, *,
                transient_periods: int, tol: float, samples_per_period: int, with_hb_error: bool,
                bias: float = 0.0) -> LimitCycle:
    """Warm Newton from ``guess``; today's path from rest where it fails or lands on an
    unstable cycle.  ``periods`` counts both (the warm attempt's periods are not hidden)."""
    period_map = _PeriodMap(plant, amplitude, forcing_frequency, bias)
    multipliers: tuple[complex, ...] | None = None
    if guess.max_multiplier > 1.0 - WARM_SLOW_MARGIN:
        # A multiplier near 1: M - I is nearly singular; today's Newton (finite differences,
        # central at tol) from the guess, only the transient skipped.
        outcome = _newton(period_map, np.array(guess.initial_state, dtype=float), tol)
        monodromy = outcome.monodromy(period_map) if outcome.reached_tol else None
    else:
        outcome, _, at_state = _warm_newton(period_map, guess, tol)
        # The multipliers' monodromy: the variational one at the state itself, from its own
        # period map (error ~3e-10, tests/test_plant_sensitivities.py: far below
        # STABILITY_SLACK, so it decides stability near |mu| = 1 too).
        monodromy = at_state if outcome.reached_tol else None
    if monodromy is not None and all(math.isfinite(v) for v in np.ravel(monodromy).tolist()):
        if multipliers is None:
            multipliers = _multipliers(monodromy)
        largest = max(abs(m) for m in multipliers)
        if largest <= 1.0 + STABILITY_SLACK:
            return _converged_cycle(period_map, outcome, monodromy, outcome.iterations,
                                    samples_per_period=samples_per_period,
                                    with_hb_error=with_hb_error, multipliers=multipliers)
    cold = _solve_with(plant, amplitude, forcing_frequency, transient_periods=transient_periods, tol=tol,
                       samples_per_period=samples_per_period, with_hb_error=with_hb_error, bias=bias)
    return replace(cold, periods=cold.periods + period_map.periods,
                   newton_iterations=cold.newton_iterations + outcome.iterations)


def _solve_with(plant: Plant, amplitude: float, forcing_frequency: float, *, transient_periods: int,
                tol: float, samples_per_period: int, with_hb_error: bool,
                bias: float = 0.0) -> LimitCycle:
    """Transient from rest, Newton shooting (with fallbacks), then the sampled period."""
    period_map = _PeriodMap(plant, amplitude, forcing_frequency, bias)
    iterations = 0
    best: tuple[float, NDArray[np.float64], NDArray[np.float64] | None] = (math.inf, np.zeros(2), None)
    settled = period_map.from_rest(transient_periods)
    for extra in (0,) + FALLBACK_TRANSIENT_PERIODS:
        if extra:
            # More brute-force settling from where the last transient stopped.
            settled = period_map.settle(settled, extra)
        if not np.all(np.isfinite(settled)):
            break
        outcome = _newton(period_map, settled, tol)
        iterations += outcome.iterations
        if outcome.reached_tol:
            monodromy = outcome.monodromy(period_map)
            multipliers = _multipliers(monodromy)
            largest = max(abs(m) for m in multipliers)
            if outcome.residual < best[0]:
                best = (outcome.residual, outcome.state, monodromy)
            if largest <= 1.0 + STABILITY_SLACK:
                return _converged_cycle(period_map, outcome, monodromy, iterations,
                                        samples_per_period=samples_per_period,
                                        with_hb_error=with_hb_error, multipliers=multipliers)
        elif outcome.residual < best[0]:
            best = (outcome.residual, outcome.state, None)
    residual, state, monodromy = best
    multipliers: tuple[complex, ...] = ()
    largest = math.nan
    if monodromy is not None:
        multipliers = _multipliers(monodromy)
        largest = float(max(abs(m) for m in multipliers))
    return LimitCycle(amplitude=amplitude, forcing_frequency=forcing_frequency, **asdict(_NAN_MEASURES),
                      periods=period_map.periods,
                      converged=False, multipliers=multipliers, max_multiplier=largest,
                      residual=residual, initial_state=(float(state[0]), float(state[1])),
                      hb_error=None, newton_iterations=iterations, bias=bias)


def find_limit_cycle(amplitude: float, forcing_frequency: float, *, fmu_path: str | Path | None = None,
                     plant: Plant | None = None,
                     transient_periods: int = DEFAULT_TRANSIENT_PERIODS,
                     tol: float = DEFAULT_TOLERANCE,
                     samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
                     with_hb_error: bool = True, bias: float = 0.0,
                     guess: LimitCycle | None = None) -> LimitCycle:
    """The limit cycle reached from rest under ``tau = A sin(Omega t) + T_b`` (see the module
    notes; ``T_b = bias`` [N m], 0 for the paper's cycles).

    Args:
        amplitude: ``A`` [N m] (any sign; ``A = 0`` gives the rest point exactly).
        forcing_frequency: ``Omega`` [rad/s], > 0.
        fmu_path: the FMU to load when ``plant`` is not given (default: dist/).
        plant: a :class:`~harness.fmu.plant.Plant` to reuse (it is reset; its parameters and
            tolerances are used).  Reusing one is what makes sweeps cheap.
        transient_periods: periods from rest before Newton starts.
        tol: residual target ``max|P(x) - x| / max|x|``.
        samples_per_period: uniform samples of the measured period.
        with_hb_error: also solve the K = 1 harmonic balance for ``hb_error`` (paper (17));
            only without a bias (the harmonic balance has none).
        bias: ``T_b`` [N m], the constant torque through the FMU's input ``tau``.
        guess: a converged neighbour's cycle (e.g. the previous grid point of a sweep):
            Newton starts at its fixed point, with the FMU's variational monodromy at each
            iterate (one period an iteration), which also gives the multipliers; where that
            fails or lands on an unstable cycle, the path from rest as without it.
            The fixed point is the same to the shooting tolerance.

    Returns:
        A :class:`LimitCycle`; ``converged=False`` (NaN measures) if the shooting failed.

    Raises:
        LimitCycleError: invalid input.  PlantError: the FMU cannot be loaded.
    """
    amplitude = _checked_amplitude(amplitude)
    forcing_frequency = _checked_omega(forcing_frequency)
    transient_periods = _checked_count(transient_periods, "transient_periods", 1)
    samples_per_period = _checked_count(samples_per_period, "samples_per_period", 8)
    tol = validation.positive(tol, "tol", LimitCycleError)
    bias = validation.finite(bias, "bias", LimitCycleError)
    if plant is None:
        with open_plant(fmu_path) as own:
            return find_limit_cycle(amplitude, forcing_frequency, plant=own, transient_periods=transient_periods,
                                    tol=tol, samples_per_period=samples_per_period,
                                    with_hb_error=with_hb_error, bias=bias, guess=guess)
    if amplitude == 0.0 and bias == 0.0:
        return _rest_point(amplitude, forcing_frequency, plant.params, with_hb_error)
    if _usable_guess(guess, bias):
        return _solve_warm(plant, amplitude, forcing_frequency, guess, transient_periods=transient_periods,
                           tol=tol, samples_per_period=samples_per_period, with_hb_error=with_hb_error,
                           bias=bias)
    return _solve_with(plant, amplitude, forcing_frequency, transient_periods=transient_periods, tol=tol,
                       samples_per_period=samples_per_period, with_hb_error=with_hb_error, bias=bias)


def limit_cycle_samples(cycle: LimitCycle, *, fmu_path: str | Path | None = None,
                        plant: Plant | None = None,
                        samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
                        periods: int = 1) -> CycleSamples:
    """``(t, u, w, theta, x, y)`` of ``periods`` periods of a converged cycle, for plots."""
    if not cycle.converged:
        raise LimitCycleError(
            f"the limit cycle at A = {cycle.amplitude!r}, Omega = {cycle.omega!r} did not converge")
    if plant is None:
        with open_plant(fmu_path) as own:
            return sample_cycle(own, cycle.amplitude, cycle.forcing_frequency, cycle.initial_state,
                                samples_per_period, periods)
    return sample_cycle(plant, cycle.amplitude, cycle.forcing_frequency, cycle.initial_state,
                        samples_per_period, periods)


def steady_path(amplitude: float, forcing_frequency: float, periods: int, *,
                fmu_path: str | Path | None = None, plant: Plant | None = None,
                settle_periods: int = 4, on_cycle: bool = False,
                samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD) -> SteadyPath:
    """The x-y path for Figs. 11-12.

    ``on_cycle=False`` (Fig. 11 as in the paper): from rest, the path for
    ``settle_periods * T <= t <= (settle_periods + periods) T`` (the transient is not
    returned; ``t`` is the time since the start from rest).  ``on_cycle=True``: ``periods``
    periods on the exact limit cycle from :func:`find_limit_cycle` (``t`` from 0, starting
    at ``x = y = theta = 0``), where a zero of ``vnet_signed`` gives an exactly closed path.
    """
    amplitude = _checked_amplitude(amplitude)
    forcing_frequency = _checked_omega(forcing_frequency)
    periods = _checked_count(periods, "periods", 1)
    settle_periods = _checked_count(settle_periods, "settle_periods", 0)
    n = _checked_count(samples_per_period, "samples_per_period", 3)
    if plant is None:
        with open_plant(fmu_path) as own:
            return steady_path(amplitude, forcing_frequency, periods, plant=own, settle_periods=settle_periods,
                               on_cycle=on_cycle, samples_per_period=n)
    if on_cycle:
        cycle = find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False)
        if not cycle.converged:
            raise LimitCycleError(
                f"no converged limit cycle at A = {amplitude!r}, Omega = {forcing_frequency!r}")
        s = sample_cycle(plant, amplitude, forcing_frequency, cycle.initial_state, n, periods)
        return SteadyPath(t=s.t, x=s.x, y=s.y, theta=s.theta, u=s.u, w=s.w)
    pieces = list(steady_path_pieces(amplitude, forcing_frequency, periods, plant=plant,
                                     settle_periods=settle_periods, samples_per_period=n,
                                     piece_periods=periods))
    (piece,) = pieces
    return piece


def steady_path_pieces(amplitude: float, forcing_frequency: float, periods: int, *,
                       plant: Plant, settle_periods: int = 4,
                       samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
                       piece_periods: int = 64) -> Iterator[SteadyPath]:
    """The path from rest of :func:`steady_path` (``on_cycle=False``) in consecutive pieces
    of ``piece_periods`` periods (the first holds the sample at ``settle_periods T``, each
    next one starts at the sample after the previous one's last): the same FMU calls and
    samples, in memory one piece at a time."""
    amplitude = _checked_amplitude(amplitude)
    forcing_frequency = _checked_omega(forcing_frequency)
    periods = _checked_count(periods, "periods", 1)
    settle_periods = _checked_count(settle_periods, "settle_periods", 0)
    n = _checked_count(samples_per_period, "samples_per_period", 3)
    piece_periods = _checked_count(piece_periods, "piece_periods", 1)
    period = 2.0 * math.pi / forcing_frequency
    plant.reset(initial_state=(0.0, 0.0),
                forcing=ForcingSpec(amplitude=amplitude, frequency=forcing_frequency, phase=0.0), start_time=0.0)
    for _ in range(settle_periods):
        plant.advance(period)
    start = plant.time
    total = n * periods
    first = 0
    while True:
        last = min(first + n * piece_periods, total)
        # sample() reads at times[0] (the current time) then advances to each later one
        times = start + np.arange(first, last + 1, dtype=float) * (period / n)
        states = plant.sample(times, outputs=False)
        keep = slice(0 if first == 0 else 1, None)
        yield SteadyPath(t=times[keep], x=states[keep, 3], y=states[keep, 4],
                         theta=states[keep, 2], u=states[keep, 0], w=states[keep, 1])
        if last == total:
            return
        first = last


# -----------------------------------------------------------------------------------------
# Public pieces for continuation (harness.analysis.continuation)
# -----------------------------------------------------------------------------------------


def period_map_derivatives(plant: Plant, amplitude: float, forcing_frequency: float,
                           state: Sequence[float], parameter: str, *,
                           central: bool = True, with_monodromy: bool = True,
                           ) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None,
                                      NDArray[np.float64], int]:
    """``P(x)``, ``dP/dx`` (the monodromy) and ``dP/dp`` through the FMU's period map.

    ``p`` is ``parameter``: ``"amplitude"`` (``A`` [N m]) or ``"forcing_frequency"``
    (``Omega`` [rad/s]; the period ``T = 2 pi / Omega`` moves with it).  Central
    differences (4 + 2 periods) when ``central``, else forward ones reusing ``P(x)``
    (2 + 1).  Returns ``(P(x), dP/dx, dP/dp, periods integrated)``; without
    ``with_monodromy`` (a central ``dP/dp`` only, 2 periods) ``P(x)`` and ``dP/dx`` are None.
    """
    if parameter not in ("amplitude", "forcing_frequency"):
        raise LimitCycleError(f"parameter {parameter!r} is not 'amplitude' or 'forcing_frequency'")
    x = np.asarray(state, dtype=float)
    period_map = _PeriodMap(plant, amplitude, forcing_frequency)
    central = central or not with_monodromy
    image = period_map(x) if with_monodromy else None
    monodromy = (None if not with_monodromy else period_map.monodromy(x) if central
                 else period_map.forward_monodromy(x, image))
    value = amplitude if parameter == "amplitude" else forcing_frequency
    step = FD_RELATIVE_STEP * max(1.0, abs(value))

    def moved(p: float) -> NDArray[np.float64]:
        a, w = (p, forcing_frequency) if parameter == "amplitude" else (amplitude, p)
        return _PeriodMap(plant, a, w)(x)

    if central:
        d_parameter = (moved(value + step) - moved(value - step)) / (2.0 * step)
        extra = 2
    else:
        d_parameter = (moved(value + step) - image) / step
        extra = 1
    return image, monodromy, d_parameter, period_map.periods + extra


def cycle_from(plant: Plant, amplitude: float, forcing_frequency: float, guess: Sequence[float], *,
               tol: float = DEFAULT_TOLERANCE,
               samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD) -> LimitCycle:
    """The periodic orbit Newton reaches from ``guess`` (no transient from rest, and stable or
    not: continuation follows both), with its multipliers and measures; ``converged=False``
    (NaN measures) if Newton does not reach ``tol``."""
    period_map = _PeriodMap(plant, amplitude, forcing_frequency)
    outcome = _newton(period_map, np.asarray(guess, dtype=float), tol)
    state = (float(outcome.state[0]), float(outcome.state[1]))
    if not outcome.reached_tol:
        return LimitCycle(amplitude=amplitude, forcing_frequency=forcing_frequency, **asdict(_NAN_MEASURES),
                          periods=period_map.periods, converged=False, multipliers=(),
                          max_multiplier=math.nan, residual=outcome.residual, initial_state=state,
                          hb_error=None, newton_iterations=outcome.iterations)
    monodromy = outcome.monodromy(period_map)
    multipliers = _multipliers(monodromy)
    samples = sample_cycle(plant, amplitude, forcing_frequency, outcome.state, samples_per_period)
    period_map.periods += 1
    return LimitCycle(amplitude=amplitude, forcing_frequency=forcing_frequency,
                      **vars(_measure(samples, period_map.period)), periods=period_map.periods,
                      converged=True, multipliers=multipliers,
                      max_multiplier=float(max(abs(m) for m in multipliers)),
                      residual=outcome.residual, initial_state=state, hb_error=None,
                      newton_iterations=outcome.iterations,
                      monodromy=tuple(tuple(float(v) for v in row) for row in monodromy))
__all__ += ["period_map_derivatives", "cycle_from"]
