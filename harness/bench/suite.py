"""Benchmarks: the FMU closed loop against pure Python, and the harness's cost per step.

Measured side by side in one process (median of ``repeats`` runs after one warm-up):

* ``turn``: the turn scenario of Section 6.2 (:func:`harness.simulation.run_turn`, FMU, on
  its default engine: native when available, ``turn["engine"]``)
  against the same closed loop (25)-(26) integrated in pure Python with
  ``scipy.integrate.solve_ivp`` (:func:`integrate_turn_scipy`).  Accuracy is matched,
  not assumed: both runs' period-mean heading is compared with a tight DOP853 solution
  (rel 1e-13) of the same loop, and scipy uses the FMU's own method (Dormand-Prince
  5(4), ``RK45``) at the loosest tolerance whose error is no larger than the FMU run's
  (which is set by the sampled controller's O(h^3) torque extrapolation at h = 0.05 s,
  not by the FMU's integrator).  The same scipy loop at the FMU's integrator tolerances
  (rel 1e-10, abs 1e-12) is reported too (``same_tolerance_*``).
* ``step``: the harness's cost per communication step (the closed-loop ``run_turn``
  divided by its number of steps, and a bare ``Plant.step`` + ``outputs`` loop) against
  a bare fmpy ``FMU2Slave.doStep`` loop on the same FMU, same step, same forcing.
* ``sweep_floor``: the whole Fig. 9 grid by the harness's sweep on 1 and 2 workers against
  the C floor of the best shooting algorithm (:func:`harness.bench.sweep.sweep_against_floor`;
  unless ``BenchConfig.sweep`` is False; ``BenchConfig.only_sweep``: nothing else).
* ``sweep_vs_c``: the shooting per point against the same shooting in C
  (:mod:`harness.bench.sweep`); ``sweep_scaling`` and ``sweep_dask``: sweeps of 1k, 10k,
  100k points and Dask on 2 workers (only with ``BenchConfig.scaling_counts``, minutes).

SI units: seconds for wall-clock times, microseconds where the key says ``_us``.
"""
from __future__ import annotations

import bisect
import math
import shutil
import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..control import HeadingReference, sample_interpolating_derivatives
from ..errors import PlantError
from ..fmu.archive import check_archive, unpack_fmu
from ..fmu.plant import Plant, Tolerances, default_fmu_path, open_plant, temporary_folder
from ..parameters import SleighParameters
from ..simulation.turn import TurnConfig, run_turn

__all__ = ["ScipyTurn", "integrate_turn_scipy", "BenchConfig", "run_benchmarks", "format_table"]

#: Tolerances of the tight reference used to measure both runs' errors.
REFERENCE_RTOL = 1e-13
REFERENCE_ATOL = 1e-14
#: Candidate RK45 relative tolerances, loosest first, for matching the FMU run's accuracy.
MATCHING_RTOLS = (1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11)
#: atol = ATOL_FACTOR * rtol for the scipy runs (the FMU's own ratio, 1e-12 / 1e-10).
ATOL_FACTOR = 1e-2


@dataclass(frozen=True, eq=False)
class ScipyTurn:
    """The pure-Python closed loop sampled on ``time`` [s].

    Attributes:
        theta_mean: trailing period-mean heading (1/T) int_{t-T}^t theta [rad].
        theta: heading [rad]; integral_torque: T_I [N m]; steps: accepted solver steps.
    """

    time: NDArray[np.float64]
    theta: NDArray[np.float64]
    theta_mean: NDArray[np.float64]
    integral_torque: NDArray[np.float64]
    steps: int


def integrate_turn_scipy(config: TurnConfig, amplitude: float, sample_times: NDArray[np.float64],
                         method: str = "RK45", rtol: float = 1e-10, atol: float = 1e-12,
                         params: SleighParameters = SleighParameters()) -> ScipyTurn:
    """The turn's closed loop (6)-(8), (4)-(5), (25)-(26) by the method of steps with scipy.

    State ``(u, w, theta, x, y, phi, phi_dot, z)`` with ``z' = theta - theta_r`` (z = 0
    before t = 0, the sleigh at rest), so ``e_theta(t) = z(t) - z(t - T)``; ``z(t - T)``
    is read from the dense output of earlier segments.  Segments end at multiples of T
    and at the kinks ``t_turn``, ``t_turn + T``, so each segment's delayed values lie in
    already integrated ones and every segment's right-hand side is smooth.
    """
    from scipy.integrate import solve_ivp

    m, b, c, i_r, alpha = (params.mass, params.wheel_offset, params.damping,
                           params.rotor_inertia, params.alpha)
    gain, period, frequency = config.ki, config.period, config.forcing_frequency
    reference: HeadingReference = config.reference
    duration = config.duration
    cuts = {k * period for k in range(1, int(duration / period) + 1)}
    cuts |= {config.turn_time, config.turn_time + period, duration}
    bounds = [0.0] + sorted(t for t in cuts if 0.0 < t <= duration)
    starts: list[float] = []
    solutions: list[Any] = []

    def delayed_z(s: float) -> float:
        if s <= 0.0:
            return 0.0
        k = bisect.bisect_right(starts, s) - 1
        return float(solutions[k](s)[7])

    state = np.zeros(8)
    steps = 0
    for a, b_end in zip(bounds[:-1], bounds[1:]):
        theta_r = reference.value(0.5 * (a + b_end))

        def rhs(t: float, s: NDArray[np.float64]) -> list[float]:
            u, w, th = s[0], s[1], s[2]
            tau = amplitude * math.sin(frequency * t) - gain * (s[7] - delayed_z(t - period))
            sin_t, cos_t = math.sin(th), math.cos(th)
            return [b * w * w - (c / m) * u, (-m * b * u * w + tau) / alpha, w,
                    u * cos_t - w * b * sin_t, u * sin_t + w * b * cos_t, s[6], -tau / i_r,
                    th - theta_r]

        sol = solve_ivp(rhs, (a, b_end), state, method=method, rtol=rtol, atol=atol,
                        dense_output=True)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on [{a:g}, {b_end:g}]: {sol.message}")
        steps += sol.t.size - 1
        starts.append(a)
        solutions.append(sol.sol)
        state = sol.y[:, -1]

    times = np.asarray(sample_times, dtype=float)
    z = np.array([delayed_z(t) if t > 0.0 else 0.0 for t in times])
    z_back = np.array([delayed_z(t - period) for t in times])
    theta = np.array([float(solutions[max(bisect.bisect_right(starts, t) - 1, 0)](t)[2])
                      for t in times])
    reference_window = np.array([reference.integral(t - period, t) for t in times])
    error = z - z_back
    return ScipyTurn(time=times, theta=theta, theta_mean=(error + reference_window) / period,
                     integral_torque=-gain * error, steps=steps)


@dataclass(frozen=True)
class BenchConfig:
    """What to measure.

    Attributes:
        repeats: timed repetitions per measurement (median reported), >= 1.
        turn: the closed-loop scenario (amplitude fixed by :func:`run_benchmarks`).
        sweep: also time the whole grid against the C floor
            (:func:`harness.bench.sweep.sweep_against_floor`).
        sweep_workers: worker counts of the harness's sweep.
        sweep_amplitudes, sweep_omegas: its grid [N m], [rad/s] (default: Fig. 9's).
        sweep_repeats: its interleaved timed runs (median), >= 2.
        only_sweep: measure the sweep alone (``sleigh bench --sweep``).
        fmu_path: the FMU (default ``dist/ChaplyginSleigh.fmu``).
        shooting: also compare the shooting per point with the C loop
            (:func:`harness.bench.sweep.shooting_against_c`) on the Fig. 9 grid thinned to
            ``shooting_resolution`` = (n_A, n_Omega).
        scaling_counts: sweep sizes of :func:`harness.bench.sweep.sweep_scaling` and the
            Dask efficiency (:func:`harness.bench.sweep.dask_efficiency`, on the largest
            count up to ``defaults.BENCH_DASK_POINTS``); empty (the default) skips both
            (minutes).
    """

    repeats: int = defaults.BENCH_REPEATS
    turn: TurnConfig = TurnConfig()
    sweep: bool = True
    sweep_workers: tuple[int, ...] = (1, 2)
    fmu_path: str | Path | None = None
    shooting: bool = True
    shooting_resolution: tuple[int, int] = defaults.BENCH_SHOOTING_RESOLUTION
    scaling_counts: tuple[int, ...] = ()
    sweep_amplitudes: tuple[float, ...] = tuple(np.linspace(0.0, 40.0, 41))
    sweep_omegas: tuple[float, ...] = tuple(np.linspace(0.5, 20.0, 40))
    sweep_repeats: int = defaults.BENCH_SWEEP_REPEATS
    only_sweep: bool = False


def _timed(function: Callable[[], Any], repeats: int) -> tuple[list[float], Any]:
    """Wall-clock seconds of ``repeats`` calls after one untimed warm-up, and the last result."""
    result = function()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        samples.append(time.perf_counter() - start)
    return samples, result


def _bare_fmpy_loop(fmu_path: Path, amplitude: float, grid: NDArray[np.float64],
                    tolerances: Tolerances = Tolerances()) -> Callable[[], None]:
    """A closure stepping a bare fmpy FMU2Slave over ``grid`` (built-in forcing A sin t)."""
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave

    check_archive(fmu_path, PlantError, verify=False)  # before fmpy reads the description
    description = read_model_description(str(fmu_path))
    unzipped = str(unpack_fmu(fmu_path, temporary_folder("sleigh-bench-"), description,
                              PlantError))
    refs = {v.name: v.valueReference for v in description.modelVariables}
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                    modelIdentifier=description.coSimulation.modelIdentifier,
                    instanceName="bare")
    fmu.instantiate()
    state = {"initialized": False}
    steps = [(float(t), float(h)) for t, h in zip(grid[:-1], np.diff(grid))]

    def loop() -> None:
        if state["initialized"]:
            fmu.reset()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([refs["forcing_amplitude"], refs["forcing_frequency"], refs["rel_tol"],
                     refs["abs_tol"]], [amplitude, 1.0, tolerances.rel_tol, tolerances.abs_tol])
        fmu.exitInitializationMode()
        state["initialized"] = True
        for t, h in steps:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close() -> None:
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)

    loop.close = close  # type: ignore[attr-defined]
    return loop


def _plant_loop(plant: Plant, amplitude: float, grid: NDArray[np.float64]) -> Callable[[], None]:
    """A closure stepping the harness Plant open loop: tau + derivatives set, outputs read.

    Deliberately not :func:`~harness.simulation.run_closed_loop`: it measures the cost of
    the plant layer alone, beside the bare fmpy loop and the whole closed loop."""
    def feedforward(t: float) -> float:
        return amplitude * math.sin(t)

    points = [float(t) for t in grid]

    def loop() -> None:
        plant.reset()
        for t, t_next in zip(points[:-1], points[1:]):
            h = t_next - t
            f0, f1, f2 = sample_interpolating_derivatives(feedforward, t, h)
            plant.step(t_next - plant.time, f0, f1, f2)
            plant.outputs()

    return loop


def _matching_tolerance(turn_config: TurnConfig, amplitude: float, grid: NDArray[np.float64],
                        tight: ScipyTurn, target_error: float) -> tuple[float, float]:
    """The loosest RK45 rtol of :data:`MATCHING_RTOLS` whose theta_mean error <= target_error."""
    error = math.inf
    for rtol in MATCHING_RTOLS:
        run = integrate_turn_scipy(turn_config, amplitude, grid, method="RK45", rtol=rtol,
                                   atol=rtol * ATOL_FACTOR)
        error = float(np.max(np.abs(run.theta_mean - tight.theta_mean)))
        if error <= target_error:
            return rtol, error
    return MATCHING_RTOLS[-1], error


def run_benchmarks(config: BenchConfig = BenchConfig()) -> dict[str, Any]:
    """All measurements, a JSON-ready dict (module docstring); first, the C loops' compiler."""
    from .closed_loop import check_reference_loops
    check_reference_loops()
    fmu_path = Path(config.fmu_path) if config.fmu_path is not None else default_fmu_path()
    if config.only_sweep:
        return {"repeats": config.sweep_repeats, "sweep_floor": _sweep_floor(config, fmu_path)}
    amplitude = config.turn.resolved_amplitude()
    turn_config = replace(config.turn, amplitude=amplitude)
    tolerances = Tolerances()
    result: dict[str, Any] = {"repeats": config.repeats}

    with open_plant(fmu_path, tolerances=tolerances) as plant:
        fmu_times, fmu_run = _timed(lambda: run_turn(turn_config, plant=plant), config.repeats)
        grid = fmu_run.time
        tight = integrate_turn_scipy(turn_config, amplitude, grid, method="DOP853",
                                     rtol=REFERENCE_RTOL, atol=REFERENCE_ATOL)
        fmu_error = float(np.max(np.abs(fmu_run.theta_mean - tight.theta_mean)))
        rtol, scipy_error = _matching_tolerance(turn_config, amplitude, grid, tight, fmu_error)
        scipy_times, scipy_run = _timed(
            lambda: integrate_turn_scipy(turn_config, amplitude, grid, method="RK45",
                                         rtol=rtol, atol=rtol * ATOL_FACTOR), config.repeats)
        same_times, same_run = _timed(
            lambda: integrate_turn_scipy(turn_config, amplitude, grid, method="RK45",
                                         rtol=tolerances.rel_tol, atol=tolerances.abs_tol),
            config.repeats)
        fmu_median, scipy_median = statistics.median(fmu_times), statistics.median(scipy_times)
        same_median = statistics.median(same_times)
        result["turn"] = {
            "fmu_s": fmu_median, "scipy_s": scipy_median, "ratio": scipy_median / fmu_median,
            "engine": fmu_run.engine,
            "fmu_error_rad": fmu_error, "scipy_error_rad": scipy_error,
            "scipy_method": "RK45", "scipy_rtol": rtol, "scipy_atol": rtol * ATOL_FACTOR,
            "scipy_steps": scipy_run.steps,
            "same_tolerance_s": same_median, "same_tolerance_ratio": same_median / fmu_median,
            "same_tolerance_error_rad": float(np.max(np.abs(same_run.theta_mean
                                                            - tight.theta_mean))),
            "fmu_rtol": tolerances.rel_tol, "fmu_atol": tolerances.abs_tol,
            "fmu_samples_s": fmu_times, "scipy_samples_s": scipy_times,
            "same_tolerance_samples_s": same_times,
        }

        steps = grid.size - 1
        plant_times, _ = _timed(_plant_loop(plant, amplitude, grid), config.repeats)
    bare = _bare_fmpy_loop(fmu_path, amplitude, grid, tolerances)
    try:
        bare_times, _ = _timed(bare, config.repeats)
    finally:
        bare.close()  # type: ignore[attr-defined]
    # The FMU issue's figure of merit: one fmpy doStep at h = 0.01 s (A = 2, 50 s).
    fine_grid = 0.01 * np.arange(5001)
    fine = _bare_fmpy_loop(fmu_path, 2.0, fine_grid, tolerances)
    try:
        fine_times, _ = _timed(fine, config.repeats)
    finally:
        fine.close()  # type: ignore[attr-defined]
    result["dostep_h001"] = {"steps": fine_grid.size - 1, "step_s": 0.01,
                             "us": statistics.median(fine_times) / (fine_grid.size - 1) * 1e6}
    harness_us = fmu_median / steps * 1e6
    plant_us = statistics.median(plant_times) / steps * 1e6
    bare_us = statistics.median(bare_times) / steps * 1e6
    result["step"] = {"steps": steps, "step_s": turn_config.step,
                      "harness_us": harness_us, "plant_us": plant_us, "fmpy_dostep_us": bare_us,
                      "ratio": harness_us / bare_us, "plant_ratio": plant_us / bare_us}

    from .closed_loop import closed_loop_against_c, startup_times

    result["closed_loop_vs_c"] = closed_loop_against_c(fmu_path, amplitude, config.repeats)
    result["startup"] = startup_times(fmu_path, config.repeats)
    if config.shooting:
        from .sweep import fig9_points, shooting_against_c

        result["sweep_vs_c"] = shooting_against_c(
            fmu_path, fig9_points(tuple(config.shooting_resolution)), config.repeats)
    if config.scaling_counts:
        from .sweep import dask_efficiency, sweep_scaling

        result["sweep_scaling"] = sweep_scaling(tuple(config.scaling_counts), fmu_path=fmu_path)
        result["sweep_dask"] = dask_efficiency(
            min(max(config.scaling_counts), defaults.BENCH_DASK_POINTS), fmu_path=fmu_path)
    if config.sweep:
        result["sweep_floor"] = _sweep_floor(config, fmu_path)
    return result


def _sweep_floor(config: BenchConfig, fmu_path: Path) -> dict[str, Any]:
    from .sweep import sweep_against_floor

    return sweep_against_floor(config.sweep_amplitudes, config.sweep_omegas,
                               repeats=config.sweep_repeats,
                               workers=tuple(config.sweep_workers), fmu_path=fmu_path)


def format_table(result: dict[str, Any]) -> str:
    """A readable table of :func:`run_benchmarks`' result."""
    if "turn" not in result:  # ``only_sweep``
        from .sweep import sweep_floor_table

        return "\n".join(sweep_floor_table(result["sweep_floor"]))
    turn, step = result["turn"], result["step"]
    lines = [
        f"median of {result['repeats']} timed runs (after one warm-up)",
        "",
        f"{'turn scenario, 300 s closed loop':<44}{'wall time':>11}   max |theta_mean error|",
        f"{'  FMU via harness (run_turn, %s engine)' % turn.get('engine', 'python'):<44}"
        f"{turn['fmu_s']:9.3f} s   "
        f"{turn['fmu_error_rad']:.2e} rad",
        f"{'  scipy RK45, matched accuracy (rtol %.0e)' % turn['scipy_rtol']:<44}"
        f"{turn['scipy_s']:9.3f} s   {turn['scipy_error_rad']:.2e} rad",
        f"{'  scipy RK45, FMU tolerances (rtol %.0e)' % turn['fmu_rtol']:<44}"
        f"{turn['same_tolerance_s']:9.3f} s   {turn['same_tolerance_error_rad']:.2e} rad",
        f"{'  ratio scipy / FMU, matched accuracy':<44}{turn['ratio']:9.2f}",
        f"{'  ratio scipy / FMU, same tolerances':<44}{turn['same_tolerance_ratio']:9.2f}",
        "",
        f"cost per communication step (h = {step['step_s']:g} s, {step['steps']} steps)",
        f"{'  harness closed loop (run_turn, %s)' % turn.get('engine', 'python'):<44}"
        f"{step['harness_us']:9.2f} us",
        f"{'  harness Plant.step + outputs':<44}{step['plant_us']:9.2f} us",
        f"{'  bare fmpy doStep':<44}{step['fmpy_dostep_us']:9.2f} us",
        f"{'  ratio closed loop / bare':<44}{step['ratio']:9.2f}",
        f"{'  ratio Plant.step / bare':<44}{step['plant_ratio']:9.2f}",
        f"{'bare fmpy doStep at h = 0.01 s (A = 2, 50 s)':<44}"
        f"{result['dostep_h001']['us']:9.2f} us",
    ]
    if "closed_loop_vs_c" in result:
        from .closed_loop import speed_table

        lines += [""] + speed_table(result["closed_loop_vs_c"], result["startup"])
    if "sweep_vs_c" in result or "sweep_scaling" in result:
        from .sweep import sweep_speed_table

        lines += [""] + sweep_speed_table(result.get("sweep_vs_c"), result.get("sweep_scaling"),
                                          result.get("sweep_dask"))
    if "sweep_floor" in result:
        from .sweep import sweep_floor_table

        lines += [""] + sweep_floor_table(result["sweep_floor"])
    return "\n".join(lines)
