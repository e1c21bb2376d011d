"""The turn scenario of Section 6.2 (Figs. 7-8): the paper's feedforward plus its integral
heading law, on one of two engines (``TurnResult.engine``):

* ``native`` (the default when it is available: the native master library and the
  controller FMU are packaged): the controller FMU, which implements the same law in C,
  and the plant (FMI 2.0 or 3.0) stepped together by the native master
  (:mod:`harness.native.master`, one C call for the whole run, the harness master's
  Gauss-Seidel exchange with the controller's output derivatives, held for an FMI 3.0
  plant as on the Python engine);
* ``python``: the same controller FMU's C core as a Python
  :class:`~harness.control.Controller` (:class:`~harness.control.ControllerCore` with
  :func:`controller_values`) through :func:`~harness.simulation.run_closed_loop`.

Both give the same period-mean heading to ~1e-13 rad (tests/test_native.py): the law
(feedforward ``A sin(Omega t)`` plus the integral law (25)-(26)) exists once, in C.

SI units: time [s], angles [rad], torques [N m], ``K_I`` [N m/(rad s)].
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .. import defaults, validation
from ..control import ControllerCore, HeadingReference
from ..errors import NativeMasterError, ScenarioError
from ..fmu.plant import OUTPUT_NAMES, Plant, open_plant
from .grid import turn_grid
from .loop import run_closed_loop
from .metrics import run_metrics

__all__ = ["TurnConfig", "TurnResult", "run_turn", "controller_values", "turn_core", "choose_engine",
           "LAW_INTEGRAL"]

#: The controller FMU's ``law`` of the paper's integral heading law (25)-(26).
LAW_INTEGRAL = 1


@dataclass(frozen=True)
class TurnConfig:
    """The turn scenario of Section 6.2 (Figs. 7-8), from rest.

    Attributes:
        ki: integral gain ``K_I`` [N m/(rad s)], >= 0 (paper 0.003).
        turn_time: switch time of theta_r [s], 0 <= turn_time < duration (paper 150).
        duration: end time [s] (paper 300).
        vnet: target net speed for the feedforward amplitude [m/s] (paper 0.2).
        forcing_frequency: ``Omega`` [rad/s]; the window is T = 2 pi / Omega.
        step: communication step [s], 0 < step <= T/8.
        heading_before, heading_after: theta_r before/after the switch [rad] (0, pi/2).
        amplitude: feedforward ``A`` [N m]; None solves (16)+(23) for ``vnet`` (negative branch).
        fmu_path: the FMU, FMI 2.0 or 3.0 (default :func:`harness.fmu.default_fmu_path`).
    """

    ki: float = defaults.KI
    turn_time: float = defaults.TURN_TIME
    duration: float = defaults.TURN_DURATION
    vnet: float = defaults.TARGET_VNET
    forcing_frequency: float = defaults.FORCING_FREQUENCY
    step: float = defaults.COMMUNICATION_STEP
    heading_before: float = defaults.HEADING_BEFORE
    heading_after: float = defaults.HEADING_AFTER
    amplitude: float | None = None
    fmu_path: str | Path | None = None

    def __post_init__(self) -> None:
        for name in ("ki", "turn_time"):
            validation.non_negative(getattr(self, name), name, ScenarioError)
        for name in ("duration", "vnet", "forcing_frequency", "step"):
            validation.positive(getattr(self, name), name, ScenarioError)
        before = validation.finite(self.heading_before, "heading_before", ScenarioError)
        after = validation.finite(self.heading_after, "heading_after", ScenarioError)
        if self.amplitude is not None:
            validation.finite(self.amplitude, "amplitude", ScenarioError)
        if self.turn_time >= self.duration:
            raise ScenarioError(f"turn_time ({self.turn_time:g} s) must be before the end of the "
                                f"run (duration {self.duration:g} s)")
        if self.step > self.period / 8.0:
            raise ScenarioError(f"step ({self.step:g} s) must be <= T/8 = {self.period / 8.0:.4g} s "
                                "(the window needs enough samples)")
        if before == after:
            raise ScenarioError("heading_before and heading_after must differ (no turn to settle)")
        if not self.duration / self.step <= defaults.MAX_LOOP_STEPS:
            raise ScenarioError(f"duration {self.duration!r} s / step {self.step!r} s is "
                                f"{self.duration / self.step:.3g} steps, more than the cap "
                                f"{defaults.MAX_LOOP_STEPS}")

    @property
    def period(self) -> float:
        """T = 2 pi / Omega [s], the window of (25)."""
        return 2.0 * math.pi / self.forcing_frequency

    @property
    def reference(self) -> HeadingReference:
        return HeadingReference(self.heading_before, self.heading_after, self.turn_time)

    def resolved_amplitude(self) -> float:
        """``amplitude``, or the feedforward solve (16)+(23) for ``vnet`` if it is None [N m]."""
        if self.amplitude is not None:
            return float(self.amplitude)
        from ..analysis.feedforward import solve_feedforward

        return solve_feedforward(self.vnet, self.forcing_frequency,
                                 sign=defaults.FEEDFORWARD_SIGN).amplitude


@dataclass(frozen=True, eq=False)
class TurnResult:
    """The closed-loop turn: sampled signals (arrays over ``time``) and summary numbers.

    Signals: ``time`` [s]; ``theta``, ``theta_mean`` (trailing period mean, the
    controller's window), ``theta_reference`` [rad]; ``u`` [m/s]; ``omega`` [rad/s];
    ``x``, ``y`` [m]; ``phi`` [rad], ``phi_dot`` [rad/s]; ``kinetic_energy`` [J];
    ``constraint_force`` [N]; ``integral_torque`` (T_I) and ``torque`` (total tau) [N m].

    Summary:
        amplitude: feedforward A [N m]; period: T [s].
        heading_before_turn: theta_mean at turn_time (window just before the turn) [rad].
        heading_final: theta_mean at the end [rad].
        settling_time: time after turn_time [s] from which theta_mean stays within
            2 % of the step of theta_after (linear interpolation between samples); NaN if
            it never settles within the run.
        vnet: net speed (12) over the last period, from duration - T to duration [m/s].
        peak_integral_torque: max |T_I| over the whole run [N m] (the start-up transient).
        peak_integral_torque_after_turn: max |T_I| for t >= turn_time [N m].
        final_integral_torque: T_I at the end [N m].
        peak_feedforward_torque: |A| [N m], for comparison.
        engine: which closed loop ran: ``"native"`` (controller FMU + native master) or
            ``"python"`` (the C core as a Python controller, run_closed_loop).
    """

    config: TurnConfig
    amplitude: float
    period: float
    time: NDArray[np.float64]
    theta: NDArray[np.float64]
    theta_mean: NDArray[np.float64]
    theta_reference: NDArray[np.float64]
    u: NDArray[np.float64]
    omega: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    phi: NDArray[np.float64]
    phi_dot: NDArray[np.float64]
    kinetic_energy: NDArray[np.float64]
    constraint_force: NDArray[np.float64]
    integral_torque: NDArray[np.float64]
    torque: NDArray[np.float64]
    heading_before_turn: float
    heading_final: float
    settling_time: float
    vnet: float
    peak_integral_torque: float
    peak_integral_torque_after_turn: float
    final_integral_torque: float
    engine: str = "python"

    @property
    def peak_feedforward_torque(self) -> float:
        return abs(self.amplitude)

    def signals(self) -> dict[str, NDArray[np.float64]]:
        """The sampled signals by name (FMU outputs, then theta_mean, integral_torque, torque)."""
        names = OUTPUT_NAMES + ("theta_mean", "integral_torque", "torque")
        return {name: getattr(self, name) for name in names}

    def summary(self) -> dict[str, float]:
        """The numbers the ``sleigh turn`` command prints."""
        return {"heading_before_turn": self.heading_before_turn,
                "heading_final": self.heading_final, "settling_time": self.settling_time,
                "vnet": self.vnet, "peak_integral_torque": self.peak_integral_torque}


def controller_values(config: TurnConfig, amplitude: float) -> dict[str, float | int]:
    """The controller FMU's parameter values for the turn ``config`` (law 1: integral):
    the one place they are written, for the native engine, the benchmark and the turn's
    SSP archive (:func:`harness.system.turn.turn_system`)."""
    return {"forcing_amplitude": amplitude, "forcing_frequency": config.forcing_frequency,
            "forcing_phase": 0.0, "law": LAW_INTEGRAL, "ki": config.ki, "turn_time": config.turn_time,
            "heading_before": config.heading_before, "heading_after": config.heading_after,
            "communication_step": config.step}


def turn_core(config: TurnConfig, amplitude: float, stop_time: float,
              controller: object | None = None) -> ControllerCore:
    """The turn's controller (feedforward plus integral law, :func:`controller_values`) as
    the controller FMU's C core for the Python loop, run to ``stop_time`` [s]; on the FMU of
    ``controller`` (a :class:`~harness.native.master.ControllerFmu`) if one is given."""
    return ControllerCore.of_parameters(controller_values(config, amplitude), stop_time=stop_time,
                                        observed=("theta_mean", "heading_torque"),
                                        fmu_path=getattr(controller, "path", None))


def choose_engine(engine: str | None, plant: Plant | None = None,
                  controller: object | None = None) -> str:
    """``engine`` checked, or (None) ``"native"`` when the native master can run (its
    library and the controller FMU are there; the plant FMI 2.0 or 3.0), else
    ``"python"``.  NativeMasterError if ``"native"`` is asked for and cannot run."""
    if engine is not None and engine not in defaults.TURN_ENGINES:
        raise ScenarioError(f"engine must be one of {', '.join(defaults.TURN_ENGINES)}, "
                            f"got {engine!r}")
    if engine == "python":
        return engine
    from ..native.master import default_controller_path, default_library_path

    library, controller_fmu = default_library_path(), default_controller_path()
    there = library.is_file() and (controller is not None or controller_fmu.is_file())
    if engine is None:
        return "native" if there else "python"
    if not library.is_file():
        raise NativeMasterError(f"the native master library is missing: {library} "
                                "(run ./build.sh)")
    if not there:
        raise NativeMasterError(f"controller FMU not found: {controller_fmu} (run ./build.sh)")
    return engine


def run_turn(config: TurnConfig, plant: Plant | None = None, *, engine: str | None = None,
             controller: object | None = None) -> TurnResult:
    """Run the turn scenario of Section 6.2 through the FMU (paper Figs. 7-8).

    ``plant`` (optional) is an already loaded :class:`~harness.fmu.plant.Plant` to reuse (it is
    reset, not closed); otherwise ``config.fmu_path`` is loaded and closed afterwards.
    ``engine``: ``"native"``, ``"python"`` or None (native when available, see
    :func:`choose_engine`).  ``controller`` (native engine, optional): a loaded
    :class:`~harness.native.master.ControllerFmu` to reuse (re-initialised, not closed).

    Raises:
        ScenarioError: bad configuration.  PlantError: FMU missing or failing.
        FeedforwardError: the feedforward amplitude cannot be solved.
        NativeMasterError: the native engine asked for but unavailable, or the controller
            FMU failing.
    """
    if not isinstance(config, TurnConfig):
        raise ScenarioError(f"config must be a TurnConfig, got {type(config).__name__}")
    if engine is not None and engine not in defaults.TURN_ENGINES:
        choose_engine(engine)  # the ScenarioError, before any FMU is loaded
    amplitude = config.resolved_amplitude()
    if plant is None:
        with open_plant(config.fmu_path) as own_plant:
            return _run_turn_on(own_plant, config, amplitude, engine, controller)
    return _run_turn_on(plant, config, amplitude, engine, controller)


def _native_signals(plant: Plant, config: TurnConfig, amplitude: float, grid,
                    controller: object | None):
    """(plant output columns, theta_mean, integral_torque, torque) from the native master."""
    from ..native.master import ControllerFmu, run_native

    own = controller is None
    instance = ControllerFmu() if own else controller
    try:
        plant.reset(start_time=float(grid[0]))
        instance.initialize(float(grid[0]), controller_values(config, amplitude),
                            float(grid[-1]))
        rows, controls, rates = run_native(plant, instance, grid, OUTPUT_NAMES)
    finally:
        if own:
            instance.close()
    columns = {name: rows[:, i].copy() for i, name in enumerate(OUTPUT_NAMES)}
    return (columns, controls[:, 1].copy(), controls[:, 2].copy(), controls[:, 0].copy(),
            rates[:, 0].copy(), rates[:, 1].copy())


def _run_turn_on(plant: Plant, config: TurnConfig, amplitude: float, engine: str | None,
                 controller: object | None) -> TurnResult:
    engine = choose_engine(engine, plant, controller)
    period = config.period
    grid = turn_grid(config.duration, config.step, config.turn_time, period)
    if engine == "native":
        columns, theta_mean, integral_torque, torque, torque_rate, torque_accel = \
            _native_signals(plant, config, amplitude, grid, controller)
        derivatives = plant.supports_input_derivatives
    else:
        law = turn_core(config, amplitude, float(grid[-1]), controller)
        # From rest, no built-in forcing: the whole torque comes through tau.
        try:
            run = run_closed_loop(plant, law, grid)
        finally:
            law.close()
        columns = run.outputs
        integral_torque = run.observations["heading_torque"]
        theta_mean = run.observations["theta_mean"]
        torque, torque_rate, torque_accel = run.torque, run.torque_rate, run.torque_accel
        derivatives = run.input_derivatives
    metrics = run_metrics(
        grid, {**columns, "theta_mean": theta_mean, "heading_torque": integral_torque,
               "torque": torque, "torque_rate": torque_rate, "torque_accel": torque_accel},
        name="turn", amplitude=amplitude, period=period,
        wheel_offset=plant.params.wheel_offset, rotor_inertia=plant.params.rotor_inertia,
        last_step=(config.turn_time, config.heading_before, config.heading_after),
        waypoint_times=None, input_derivatives=derivatives)
    after = grid >= config.turn_time
    before_index = int(np.searchsorted(grid, config.turn_time))
    settle = metrics["settling_time"]
    return TurnResult(
        config=config, amplitude=amplitude, period=period, time=grid,
        theta_mean=theta_mean, theta_reference=np.where(after, config.heading_after,
                                                        config.heading_before),
        integral_torque=integral_torque, torque=torque, engine=engine,
        heading_before_turn=float(theta_mean[before_index]),
        heading_final=metrics["heading_final"],
        settling_time=math.nan if settle is None else settle,
        vnet=metrics["vnet_final"],
        peak_integral_torque=metrics["peak_heading_torque"],
        peak_integral_torque_after_turn=float(np.max(np.abs(integral_torque[after]))),
        final_integral_torque=float(integral_torque[-1]),
        **columns)
