"""The averaged model of the sleigh under ``tau = A sin(Omega t) + T_b``: turning orbits.

SI units: ``A``, ``T_b`` [N m], ``Omega`` [rad/s], ``T = 2 pi / Omega`` [s], lengths [m],
angles [rad].  With a constant bias ``T_b`` the reduced dynamics (paper (6)-(7)) of
``(u, omega)`` still have a stable period-``T`` orbit (found by the one shooting,
:func:`harness.analysis.limit_cycle.find_limit_cycle`, the bias entering through the FMU's
input ``tau``).  Over each period on it the sleigh makes the same rigid motion of the plane:
a rotation by ``dtheta = theta(T) - theta(0)`` and, from ``theta(0) = 0``, a displacement
``d`` of the centre of mass.  A rigid motion with ``dtheta != 0`` is a rotation about a
centre ``c`` (``d = (Rot(dtheta) - I)(p(0) - c)``), so the centre-of-mass positions at
``t = kT`` (phase 0 of the forcing) lie on the circle about ``c`` of radius, exactly,

    radius = |d| / (2 |sin(dtheta / 2)|),

and the sleigh's mean yaw rate is ``yaw_rate_mean = dtheta / T``.  The period-mean position
``p_bar = (1/T) int_0^T p dt`` (the position the heading laws steer) lies on a circle about
the same centre: the trailing mean ``p_bar(t)`` over ``[t - T, t]`` is at a distance from
``c`` that varies (slightly) with the phase of ``t``; ``mean_radius`` is its average over the
phases.  The unicycle model the path follower and the planner use is that circle's: mean
speed ``mean_speed = mean_radius |dtheta| / T`` and signed curvature ``curvature =
sign(dtheta) / mean_radius`` [1/m] (> 0 ccw).  On a turning orbit the period-mean heading
``theta_bar(t)`` is not the direction of travel of ``p_bar(t)`` (the chord ``p(t) - p(t - T)``):
they differ by ``crab_angle`` (averaged over the phases, [rad]; 0 on the symmetric straight
orbit), which a heading law on ``theta_bar`` must add to the path's tangent.

:func:`turning_orbit` computes one orbit; :func:`solve_bias` the inverse (the ``T_b`` that
gives a radius or a mean yaw rate, a 1-D root find on the shooting, within a torque limit);
:class:`AveragedModel` the map over ``(A, T_b)`` at a fixed ``Omega`` (computed once and
cached, :func:`averaged_model`), with cubic interpolation.

Accuracy of the map against direct shooting at off-node points (measured,
``tests/test_turning.py::test_map_against_direct_shooting_and_its_cache``; worst relative
errors of curvature, mean speed, crab angle, yaw rate and the inverse ``T_b(kappa)``):

* a path scenario's map (one amplitude, 17 biases on ``+-0.006`` N m, ``A = -1.14`` N m,
  ``Omega = 1``): 6e-9, 3e-9, 2e-8, 4e-9 and 5e-7 (the inverse is the linear interpolation
  of a 16x finer table);
* a 2-D map (amplitudes 0.7..1.0 N m, 0.1 apart, x 9 biases on ``+-0.02`` N m): 1.5e-3,
  1.2e-3, 9.5e-3, 6.8e-4 and 2.1e-3 (the bias spacing, 0.005 N m, dominates: at a
  node amplitude the first four are still 9.9e-4, 3.4e-4, 7.1e-3 and 6.5e-4; a scenario's
  map spaces its biases ~0.0007 N m apart).

The curvature is interpolated as ``yaw_rate / mean_speed`` (10x better than its own table
across amplitudes).

Why this module is long: one orbit's rigid-motion geometry, the inverse root find and the
cached map are one model (the map is a grid of the same orbits, its inverse the same root
find's question asked of the interpolant); split, they would share every private helper.
"""
from __future__ import annotations

import bisect
import hashlib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from .. import validation
from ..errors import LimitCycleError, PathError
from ..fmu.plant import Plant, open_plant
from .splines import cubic_spline

__all__ = ["TurningOrbit", "turning_orbit", "solve_bias", "AveragedModel", "averaged_model",
           "cache_folder"]

#: Uniform samples of the measured period (the mean position is a Simpson integral of them).
TURNING_SAMPLES = 256
#: Relative tolerance of the root find of :func:`solve_bias` on T_b.
BIAS_TOLERANCE = 1e-12
#: Nodes of a map axis, at most (a user's request is capped).
MAX_MAP_NODES = 200


@dataclass(frozen=True)
class TurningOrbit:
    """The periodic orbit under ``A sin(Omega t) + T_b`` and its rigid motion per period.

    Attributes:
        amplitude, bias [N m]; forcing_frequency [rad/s];
        converged: the shooting converged on a stable orbit (else the measures are NaN);
        yaw_rate_mean: ``dtheta / T`` [rad/s];
        radius: of the circle through the centre-of-mass positions at ``t = kT`` [m]
            (inf when ``dtheta = 0``);
        mean_radius: of the circle of the period-mean positions [m];
        curvature: ``sign(dtheta) / mean_radius`` [1/m];
        mean_speed: ``mean_radius |dtheta| / T`` [m/s] (``vnet`` when ``dtheta = 0``);
        vnet: paper (12), ``|d| / T`` [m/s];
        heading_change: ``dtheta`` [rad]; displacement: ``d`` [m] (from ``theta(0) = 0``);
        crab_angle: ``theta_bar`` minus the direction of travel of ``p_bar`` [rad];
        floquet_multipliers: of the reduced ``(u, omega)`` orbit;
        initial_state: ``(u, omega)`` at phase 0 [m/s, rad/s].
    """

    amplitude: float
    forcing_frequency: float
    bias: float
    converged: bool
    yaw_rate_mean: float
    radius: float
    mean_radius: float
    curvature: float
    mean_speed: float
    vnet: float
    heading_change: float
    displacement: tuple[float, float]
    floquet_multipliers: tuple[complex, ...]
    initial_state: tuple[float, float]
    residual: float = math.nan
    crab_angle: float = math.nan

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.forcing_frequency

    @property
    def multipliers_json(self) -> list[list[float]]:
        return [[float(m.real), float(m.imag)] for m in self.floquet_multipliers]


def _simpson_weights(n: int) -> NDArray[np.float64]:
    """Weights of (1/T) int_0^T over n + 1 uniform samples (endpoints included, n even)."""
    weights = np.ones(n + 1)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    return weights / (3.0 * n)


def turning_orbit(amplitude: float, forcing_frequency: float, bias: float, *,
                  plant: Plant | None = None, fmu_path: str | Path | None = None) -> TurningOrbit:
    """The orbit under ``tau = A sin(Omega t) + T_b`` (see the module notes).

    Raises:
        LimitCycleError: a non-finite amplitude or bias, or Omega <= 0.  PlantError.
    """
    from ..analysis.limit_cycle import find_limit_cycle, sample_cycle

    amplitude = validation.finite(amplitude, "amplitude", LimitCycleError)
    bias = validation.finite(bias, "bias", LimitCycleError)
    forcing_frequency = validation.positive(forcing_frequency, "omega", LimitCycleError, " rad/s")
    if plant is None:
        with open_plant(fmu_path) as own:
            return turning_orbit(amplitude, forcing_frequency, bias, plant=own)
    cycle = find_limit_cycle(amplitude, forcing_frequency, plant=plant, bias=bias,
                             with_hb_error=False, samples_per_period=TURNING_SAMPLES)
    nan = math.nan
    if not cycle.converged:
        return TurningOrbit(amplitude, forcing_frequency, bias, False, nan, nan, nan, nan, nan, nan,
                            nan, (nan, nan), cycle.multipliers, cycle.initial_state, cycle.residual)
    period = cycle.period
    dtheta = cycle.heading_change
    dx, dy = cycle.displacement_x, cycle.displacement_y
    chord = math.hypot(dx, dy)
    n = TURNING_SAMPLES
    if amplitude == 0.0 and bias == 0.0:
        xs = ys = thetas = np.zeros(2 * n + 1)
    else:   # two periods: every trailing window [t_j, t_j + T], j = 0..n-1
        samples = sample_cycle(plant, amplitude, forcing_frequency, cycle.initial_state,
                               n, periods=2, bias=bias)
        xs, ys, thetas = samples.x, samples.y, samples.theta
    windows = np.lib.stride_tricks.sliding_window_view
    weights = _simpson_weights(n)
    mean_x = windows(xs, n + 1)[:n] @ weights
    mean_y = windows(ys, n + 1)[:n] @ weights
    mean_theta = windows(thetas, n + 1)[:n] @ weights
    travel = np.arctan2(ys[n:2 * n] - ys[:n], xs[n:2 * n] - xs[:n])
    crab = mean_theta - travel
    crab = float(np.mean((crab + math.pi) % (2.0 * math.pi) - math.pi)) if chord > 0.0 else 0.0
    half = 0.5 * dtheta
    if dtheta == 0.0 or abs(math.sin(half)) * 1e12 <= chord:
        radius = mean_radius = math.inf
        curvature, mean_speed = 0.0, chord / period
    else:
        radius = chord / (2.0 * abs(math.sin(half)))
        # the centre c = (I - Rot)^(-1) d (p(0) = 0), by the closed form of the 2x2 inverse
        cos_t, sin_t = math.cos(dtheta), math.sin(dtheta)
        a, b = 1.0 - cos_t, sin_t            # I - Rot = [[a, b], [-b, a]]
        det = a * a + b * b
        cx, cy = (a * dx - b * dy) / det, (b * dx + a * dy) / det
        mean_radius = float(np.mean(np.hypot(mean_x - cx, mean_y - cy)))
        curvature = math.copysign(1.0 / mean_radius, dtheta)
        mean_speed = mean_radius * abs(dtheta) / period
    return TurningOrbit(amplitude, forcing_frequency, bias, True, dtheta / period, radius,
                        mean_radius, curvature, mean_speed, chord / period, dtheta, (dx, dy),
                        cycle.multipliers, cycle.initial_state, cycle.residual, crab)


def solve_bias(amplitude: float, forcing_frequency: float, *, radius: float | None = None,
               yaw_rate: float | None = None, torque_limit: float, plant: Plant | None = None,
               fmu_path: str | Path | None = None) -> TurningOrbit:
    """The orbit whose ``radius`` [m] (> 0 turning left/ccw, < 0 right/cw) or
    ``yaw_rate_mean`` [rad/s] is the given one, with ``|T_b| <= torque_limit`` [N m].

    A root of ``f(T_b) = 1/radius(T_b) - 1/radius`` (signed) or ``yaw_rate_mean(T_b) -
    yaw_rate`` on ``[0, +-torque_limit]`` (``f(0) = 0`` side: the straight orbit), by Brent's
    method on the shooting.  The root is kept in the cache (:func:`cache_folder`, a file keyed
    as the averaged model's, with the target and the limit): a second call shoots its orbit
    once, without the search (or scipy.optimize's import, ~1 s).

    Raises:
        PathError: neither or both targets, a bad limit, or no bias within the limit
            reaches the target (one line naming the target and what the limit reaches).
    """
    if (radius is None) == (yaw_rate is None):
        raise PathError("give exactly one of radius and yaw_rate")
    limit = validation.positive(torque_limit, "torque_limit", PathError, " N m")
    if not math.isfinite(limit):
        raise PathError(f"torque_limit must be finite to bound the bias, got {torque_limit!r}")
    if radius is not None:
        radius = validation.finite(radius, "radius", PathError)
        if radius == 0.0:
            raise PathError("radius must not be 0 m (give a signed radius: > 0 ccw, < 0 cw)")
        target, name, unit = 1.0 / radius, "radius", "m"
    else:
        target = validation.finite(yaw_rate, "yaw_rate", PathError)
        name, unit = "yaw_rate", "rad/s"
        if target == 0.0:
            raise PathError("yaw_rate must not be 0 rad/s (the straight orbit has T_b = 0)")
    if plant is None:
        with open_plant(fmu_path) as own:
            return solve_bias(amplitude, forcing_frequency, radius=radius, yaw_rate=yaw_rate,
                              torque_limit=limit, plant=own)
    file = cache_folder() / "solve-bias-{}.json".format(_cache_key(
        plant, forcing_frequency, np.array([float(amplitude)]), np.array([]),
        solve=name, target=float(target).hex(), torque_limit=float(limit).hex()))
    known = _cached_bias(file, limit)
    if known is not None:   # the root found before: its orbit, without the search
        orbit = turning_orbit(amplitude, forcing_frequency, known, plant=plant)
        if orbit.converged:
            return orbit
    orbit = _solve_bias(amplitude, forcing_frequency, radius, yaw_rate, target, name, unit, limit,
                        plant)
    try:
        from ..fileio import atomic_write_text

        file.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(file, json.dumps({"bias": float(orbit.bias).hex()}))
    except OSError:
        pass   # a cache that cannot be written is skipped
    return orbit


def _cached_bias(file: Path, limit: float) -> float | None:
    """The bias [N m] a :func:`solve_bias` cache file holds, or None (missing, unreadable,
    or not a finite number within the limit)."""
    try:
        if file.stat().st_size > 1000:
            return None
        bias = float.fromhex(json.loads(file.read_text())["bias"])
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    return bias if math.isfinite(bias) and abs(bias) <= limit else None


def _solve_bias(amplitude: float, forcing_frequency: float, radius: float | None,
                yaw_rate: float | None, target: float, name: str, unit: str, limit: float,
                plant: Plant) -> TurningOrbit:
    """The root find of :func:`solve_bias` (Brent's method on the shooting)."""
    orbits: dict[float, TurningOrbit] = {}

    def measure(bias: float) -> float:
        orbit = turning_orbit(amplitude, forcing_frequency, bias, plant=plant)
        orbits[bias] = orbit
        value = (1.0 / orbit.radius * math.copysign(1.0, orbit.heading_change)
                 if radius is not None else orbit.yaw_rate_mean)
        if not orbit.converged:
            raise PathError(f"no converged orbit at A = {amplitude!r}, T_b = {bias!r} N m "
                            f"while solving for {name} = {_given(radius, yaw_rate)!r} {unit}")
        return value - target

    edge = math.copysign(limit, target)
    reach = measure(edge) + target
    if (reach - target) * math.copysign(1.0, target) < 0.0:
        reached = (f"radius {1.0 / reach:.6g} m" if radius is not None and reach != 0.0
                   else f"{name} {reach:.6g} {unit}")
        raise PathError(f"no bias within the torque limit {limit:g} N m reaches {name} = "
                        f"{_given(radius, yaw_rate)!r} {unit} at A = {amplitude!r} N m, "
                        f"Omega = {forcing_frequency!r} rad/s (T_b = {edge:g} N m gives {reached})")
    from scipy.optimize import brentq

    bias = brentq(measure, 0.0, edge, xtol=BIAS_TOLERANCE * limit, rtol=4 * np.finfo(float).eps,
                  maxiter=100)
    return orbits[bias] if bias in orbits else turning_orbit(amplitude, forcing_frequency, bias,
                                                             plant=plant)


def _given(radius: float | None, yaw_rate: float | None) -> float:
    return radius if radius is not None else yaw_rate  # type: ignore[return-value]


# -----------------------------------------------------------------------------------------
# The map over (A, T_b)
# -----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class AveragedModel:
    """The averaged unicycle model ``(mean_speed, yaw_rate, curvature, crab_angle)`` over ``(A, T_b)`` at
    one ``Omega`` (rows: amplitudes, columns: biases), with cubic interpolation (a cubic
    spline in ``T_b``; in ``A`` too with 4 or more nodes, else of lower degree)."""

    forcing_frequency: float
    amplitudes: NDArray[np.float64]
    biases: NDArray[np.float64]
    mean_speed: NDArray[np.float64]
    yaw_rate: NDArray[np.float64]
    curvature: NDArray[np.float64]
    crab_angle: NDArray[np.float64]
    _inverse: dict = field(default_factory=dict, repr=False)
    _splines: dict = field(default_factory=dict, repr=False)

    def _interpolate(self, table: NDArray[np.float64], amplitude: float, bias: float) -> float:
        return self._spline(table)(amplitude, bias)

    def _spline(self, table: NDArray[np.float64]):
        """The interpolant ``(amplitude, bias) -> value`` of ``table`` (built once)."""
        key = id(table)
        spline = self._splines.get(key)
        if spline is None:
            if self.amplitudes.size == 1:
                spline = self._splines[key] = _cubic_in_bias(cubic_spline(self.biases, table[0]))
            else:
                from scipy.interpolate import RectBivariateSpline

                two = RectBivariateSpline(self.amplitudes, self.biases, table,
                                          kx=min(3, self.amplitudes.size - 1), ky=3)
                spline = self._splines[key] = lambda a, b: float(two(a, b)[0, 0])
        return spline

    def speed_at(self, amplitude: float, bias: float) -> float:
        """Mean speed [m/s] of the period-mean position."""
        return self._interpolate(self.mean_speed, amplitude, bias)

    def yaw_rate_at(self, amplitude: float, bias: float) -> float:
        """Mean yaw rate [rad/s]."""
        return self._interpolate(self.yaw_rate, amplitude, bias)

    def curvature_at(self, amplitude: float, bias: float) -> float:
        """Signed curvature [1/m] of the period-mean path: ``yaw_rate / mean_speed`` (an
        identity of the orbit, see the module notes), both interpolated; the curvature's own
        table interpolates ~10x worse across amplitudes (it varies faster with ``A``)."""
        return self.yaw_rate_at(amplitude, bias) / self.speed_at(amplitude, bias)

    def crab_angle_at(self, amplitude: float, bias: float) -> float:
        """``theta_bar`` minus the direction of travel [rad]."""
        return self._interpolate(self.crab_angle, amplitude, bias)

    def bias_for_curvature(self, amplitude: float, curvature: float) -> float:
        """``T_b`` [N m] whose orbit's mean path has ``curvature`` [1/m] at ``amplitude``,
        clipped to the map's bias range (the curvature is monotonic in ``T_b`` on it;
        checked when the table is built)."""
        return self._inverse_table(amplitude)(curvature)

    def _inverse_table(self, amplitude: float):
        """``curvature -> T_b`` at ``amplitude`` (of :meth:`bias_for_curvature`, built once)."""
        key = round(float(amplitude), 12)
        table = self._inverse.get(key)
        if table is None:
            fine = np.linspace(self.biases[0], self.biases[-1], 16 * (self.biases.size - 1) + 1)
            values = np.array([self.curvature_at(amplitude, b) for b in fine])
            if not np.all(np.diff(values) > 0.0):
                raise PathError(f"the averaged model's curvature is not increasing in T_b at "
                                f"A = {amplitude!r} N m on [{self.biases[0]:g}, {self.biases[-1]:g}] N m")
            table = self._inverse[key] = _linear(values, fine)
        return table

    def feedforward_lookups(self, amplitude: float):
        """``(bias_of, speed_of, crab_of)`` at ``amplitude``: ``bias_of(kappa)`` is
        :meth:`bias_for_curvature`, ``speed_of(A, T_b)`` :meth:`speed_at` and ``crab_of(A,
        T_b)`` :meth:`crab_angle_at` (the same functions, without the caches' look-ups the
        path follower would repeat at every step)."""
        return (self._inverse_table(amplitude), self._spline(self.mean_speed),
                self._spline(self.crab_angle))


def _cubic_in_bias(spline):
    """``lambda a, b: spline(b)`` in plain floats for a
    :class:`~harness.motion.splines.PiecewiseCubic` (the follower asks at every step, and a
    numpy call costs ~10 us): the piece holding ``b`` (the end pieces extended beyond the
    knots), its local cubic summed in the order of ``PiecewiseCubic.__call__`` (``c3 + c2 s
    + c1 s^2 + c0 s^3``, powers by repeated products), so the value is its bit for bit
    (``tests/test_turning.py``)."""
    knots = spline.x.tolist()
    pieces = [tuple(spline.c[:, k].tolist()) for k in range(spline.c.shape[1])]
    last = len(pieces) - 1
    bisect_right = bisect.bisect_right

    def value(amplitude: float, bias: float) -> float:
        k = bisect_right(knots, bias) - 1
        k = 0 if k < 0 else (last if k > last else k)
        s = bias - knots[k]
        c0, c1, c2, c3 = pieces[k]
        z = s * s
        return (((0.0 + c3) + c2 * s) + c1 * z) + c0 * (z * s)

    return value


def _linear(nodes: NDArray[np.float64], values: NDArray[np.float64]):
    """``lambda x: np.interp(x, nodes, values)`` in plain floats, numpy's arithmetic (the
    slope of the interval times the offset from its left node; held ends), bit for bit."""
    xs, ys = nodes.tolist(), values.tolist()
    last = len(xs) - 1
    bisect_right = bisect.bisect_right

    def value(x: float) -> float:
        if x > xs[last]:
            return ys[last]
        if x < xs[0]:
            return ys[0]
        if x != x:
            return x
        j = bisect_right(xs, x) - 1
        if j >= last:
            return ys[last]
        if xs[j] == x:
            return ys[j]
        slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
        result = slope * (x - xs[j]) + ys[j]
        if result != result:
            result = slope * (x - xs[j + 1]) + ys[j + 1]
            if result != result and ys[j] == ys[j + 1]:
                result = ys[j]
        return result

    return value


def cache_folder() -> Path:
    """``$SLEIGH_CACHE`` or ``$XDG_CACHE_HOME/sleigh`` (default ``~/.cache/sleigh``)."""
    override = os.environ.get("SLEIGH_CACHE")
    if override:
        return Path(override)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sleigh"


def _cache_key(plant: Plant, forcing_frequency: float, amplitudes: NDArray[np.float64],
               biases: NDArray[np.float64], **extra: str) -> str:
    from .. import __version__

    digest = hashlib.sha256(Path(plant.path).read_bytes()).hexdigest()
    p, t = plant.params, plant.tolerances
    text = json.dumps({"harness": __version__, "fmu": digest, "omega": float(forcing_frequency).hex(),
                       "parameters": [float(v).hex() for v in (p.mass, p.inertia, p.rotor_inertia,
                                                               p.wheel_offset, p.damping)],
                       "tolerances": [float(t.rel_tol).hex(), float(t.abs_tol).hex()],
                       "amplitudes": [float(a).hex() for a in amplitudes],
                       "biases": [float(b).hex() for b in biases],
                       "samples": TURNING_SAMPLES, **extra}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _axis(values: Sequence[float], name: str) -> NDArray[np.float64]:
    array = np.asarray(values, dtype=float).ravel()
    if array.size == 0 or array.size > MAX_MAP_NODES or not np.all(np.isfinite(array)):
        raise PathError(f"the averaged model's {name} must be 1..{MAX_MAP_NODES} finite numbers")
    if array.size > 1 and not np.all(np.diff(array) > 0.0):
        raise PathError(f"the averaged model's {name} must increase")
    return array


def averaged_model(forcing_frequency: float, amplitudes: Sequence[float], biases: Sequence[float],
                   *, plant: Plant, cache: bool = True) -> AveragedModel:
    """The map over ``amplitudes x biases`` (each a shooting, :func:`turning_orbit`), read
    from the cache (:func:`cache_folder`, a file keyed by the harness version, the FMU's
    digest, the plant's parameters and tolerances, ``Omega`` and the grid) when there,
    else computed and written there atomically (a cache that cannot be written is skipped).

    Raises:
        PathError: a bad grid, or an orbit of the grid that does not converge.
    """
    from ..fileio import atomic_path

    forcing_frequency = validation.positive(forcing_frequency, "omega", PathError, " rad/s")
    amplitude_axis, bias_axis = _axis(amplitudes, "amplitudes"), _axis(biases, "biases")
    if bias_axis.size < 4:
        raise PathError("the averaged model needs at least 4 biases (a cubic spline)")
    shape = (amplitude_axis.size, bias_axis.size)
    file = cache_folder() / f"averaged-model-{_cache_key(plant, forcing_frequency, amplitude_axis, bias_axis)}.npz"
    if cache and file.is_file():
        try:
            with np.load(file, allow_pickle=False) as stored:
                tables = [np.array(stored[name], dtype=float) for name in
                          ("mean_speed", "yaw_rate", "curvature", "crab_angle")]
            if all(t.shape == shape and np.all(np.isfinite(t)) for t in tables):
                return AveragedModel(forcing_frequency, amplitude_axis, bias_axis, *tables)
        except (OSError, ValueError, KeyError):
            pass   # an unreadable cache is recomputed
    tables = [np.empty(shape) for _ in range(4)]
    for i, amplitude in enumerate(amplitude_axis.tolist()):
        for j, bias in enumerate(bias_axis.tolist()):
            orbit = turning_orbit(amplitude, forcing_frequency, bias, plant=plant)
            if not orbit.converged:
                raise PathError(f"the averaged model: no converged orbit at A = {amplitude!r} N m, "
                                f"T_b = {bias!r} N m, Omega = {forcing_frequency!r} rad/s")
            for table, value in zip(tables, (orbit.mean_speed, orbit.yaw_rate_mean, orbit.curvature,
                                             orbit.crab_angle)):
                table[i, j] = value
    if cache:
        try:
            file.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(file) as temporary:
                with open(temporary, "wb") as stream:
                    np.savez(stream, mean_speed=tables[0], yaw_rate=tables[1], curvature=tables[2],
                             crab_angle=tables[3])
        except OSError:
            pass
    return AveragedModel(forcing_frequency, amplitude_axis, bias_axis, *tables)
