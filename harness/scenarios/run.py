"""Running a validated scenario: its controllers, grid and closed loop, and its metrics.

SI units.  The controllers are summed (the paper's (26) and beyond)::

    tau = feedforward (A sin(Omega t), or the speed loop's A_k sin(Omega t))
          + heading law T_I (integral (25)-(26) | pd | waypoints | a user Controller)
          + torque noise (held over each step)

``A`` is the scenario's ``amplitude``, or the feedforward for ``vnet`` designed on the
``[model]`` parameters (K harmonics, or "exact": shooting through the FMU with the model's
parameters).  The loop runs on the ``[plant]`` parameters.

Metrics (:func:`metrics`; definitions of issue 10):
  * ``heading_final``: theta_bar at the end [rad];
  * ``settling_time``: from the last reference step's time until theta_bar stays within 2 %
    of that step of its new value [s] (None without a step or if not settled);
  * ``overshoot``: max over t >= that time of (theta_bar - theta_new) sign(step) / |step|,
    at least 0 (None without a step);
  * ``vnet_final``: net speed (12) over the last period [m/s];
  * ``peak_heading_torque``: max |T_I| over the run [N m];
  * ``waypoint_times``: times the waypoints were reached [s];
  * ``cross_track_rms``, ``cross_track_max`` (a ``[path]`` scenario): the RMS (time-weighted,
    trapezoid) and the largest absolute value of the signed distance ``cross_track`` of the
    period-mean position ``(x_bar, y_bar)`` from the reference path [m], for ``t >= T`` (after
    the first period on it: the sleigh starts on the path and ``x_bar`` needs one period);
  * a ``[plan]`` scenario (:mod:`harness.motion.planning`; the period means are defined
    from ``t = T``): ``arrival_time``, the first ``t >= T`` at which the period-mean
    position ``(x_bar, y_bar)`` is within ``heading.acceptance_radius`` of the goal [s] (None
    if never); ``goal_error``, the least distance of ``(x_bar, y_bar)`` from the goal over
    ``t >= T`` [m]; ``goal_heading_error``, ``theta_bar`` minus the goal heading, wrapped to
    [-pi, pi), at that closest approach [rad]; ``min_clearance``, the least distance of the
    centre of mass ``(x, y)`` (every communication point) from every obstacle's edge [m]
    (< 0: inside one; None without obstacles); ``path_length``, the planned Dubins length [m];
    ``planning_time``, the planner's wall time [s]; ``plan_iterations`` (RRT*) and
    ``turning_radius``, the Dubins radius planned with [m];
  * ``energy``: work of the rotor's motor, int tau_m phi_dot dt [J], ``tau_m = I_r (omega' +
    phi'')`` the torque the motor applies to the rotor and ``phi_dot`` the rotor's rate
    relative to the sleigh.  With ``-I_r phi'' = tau`` integration by parts gives exactly

        W = I_r [omega phi_dot] + (I_r/2) [phi_dot^2] + int tau omega dt,

    and ``int tau omega dt`` is summed step by step with the torque the plant was given over
    each step (FMI 2.0: the Taylor polynomial of value, rate, acceleration; FMI 3.0: the
    held value) times ``omega`` of the cubic Hermite interpolant of ``theta`` (3-point Gauss,
    exact for that polynomial).  ``dissipated``: int c u^2 dt [J] (trapezoid with the Hermite
    end correction, ``u'`` from (6)).  ``energy - dissipated`` is the change of the kinetic
    energy (1) (a test checks it).

Why this module is long: it is where a scenario file becomes controllers (every law, the
feedforwards, the path follower and its averaged model) and where a run becomes its signals
and metrics; the energy integrals and the path's cross-track share those signals.
"""
from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..control import (Controller, PeriodMeans, ReferenceSchedule, SaturatedHeading,
                       SumOfControllers, TorqueCommand)
from ..control.base import checked_command, observations_of
from ..errors import INTERRUPTS, ControllerError, HarnessError, ScenarioError
from ..fmu.plant import OUTPUT_NAMES, open_plant
from ..simulation.grid import communication_grid
from ..simulation.loop import ClosedLoopRun, run_closed_loop
from ..simulation.metrics import cross_track_stats, goal_approach
from ..simulation.metrics import motor_work as run_motor_work
from ..simulation.metrics import obstacle_clearance, run_metrics
from .spec import LAWS, Scenario, law_class

__all__ = ["ScenarioSetup", "ScenarioResult", "prepare", "run_scenario", "metrics",
           "native_core", "choose_scenario_engine",
           "feedforward_amplitude", "feedforward_design"]


@dataclass
class ScenarioSetup:
    """A scenario ready to run: its controller parts and communication grid."""

    scenario: Scenario
    amplitude: float
    feedforward: Controller
    heading: Controller | None
    noise: Controller | None
    grid: NDArray[np.float64]
    #: whether the plant integrated the torque's Taylor polynomial (set by run_scenario)
    input_derivatives: bool = True
    #: one-line warnings found while preparing (harmonic-balance truncation)
    warnings: tuple[str, ...] = ()
    #: a [plan] scenario's planned path (its ``scenario`` then carries it as the [path])
    plan: Any = None

    @property
    def initial_state(self) -> tuple[float, ...] | None:
        """(u, omega, theta, x, y): at rest at a plan's start pose; None: at rest at 0."""
        if self.scenario.plan is None:
            return None
        x, y, heading = self.scenario.plan.start
        return (0.0, 0.0, heading, x, y)

    @property
    def controller(self) -> SumOfControllers:
        parts: list[Controller] = []
        for part in (self.feedforward, self.heading, self.noise):   # the core is all three
            if part is not None and all(part is not p for p in parts):
                parts.append(part)
        return SumOfControllers(parts)


@dataclass(frozen=True, eq=False)
class ScenarioResult:
    """A scenario's run: the closed-loop samples, derived signals and metrics."""

    scenario: Scenario
    run: ClosedLoopRun
    signals: Mapping[str, NDArray[np.float64]]
    metrics: Mapping[str, Any]
    waypoints: tuple[tuple[float, float], ...]


def feedforward_amplitude(scenario: Scenario, vnet: float | None = None) -> float:
    """``A`` [N m]: the fixed amplitude, or the feedforward for ``vnet`` (default: the
    scenario's) on the [model]."""
    return feedforward_design(scenario, vnet)[0]


def feedforward_design(scenario: Scenario, vnet: float | None = None) -> tuple[float, list[str]]:
    """(``A`` [N m], warnings): the fixed amplitude, or the feedforward for ``vnet`` (default:
    the scenario's) on the [model]; a K-harmonic feedforward is shot through the FMU on the
    [model] parameters and warned of (one line,
    :func:`~harness.analysis.exact_feedforward.truncation_warning`, as ``sleigh feedforward``
    does) when its exact v_net misses the target by more than ``defaults.TRUNCATION_WARNING``."""
    forcing = scenario.forcing
    if forcing.amplitude is not None and vnet is None:
        return forcing.amplitude, []
    vnet = forcing.vnet if vnet is None else vnet
    assert vnet is not None
    key = (_file_identity(scenario.fmu), scenario.model, float(vnet), float(forcing.omega),
           str(forcing.harmonics))
    if key not in _DESIGNS:
        _DESIGNS[key] = _design(scenario, vnet)
    amplitude, warning = _DESIGNS[key]
    return amplitude, ([] if warning is None else [f"{scenario.file}: {warning}"])


#: The feedforward designs made in this process (``sleigh run`` of several files on one
#: [model] and target solves each once): (FMU file identity, [model], vnet, Omega,
#: harmonics) -> (A, warning or None).
_DESIGNS: dict[tuple, tuple[float, str | None]] = {}


def _file_identity(path) -> tuple:
    """The FMU a design was made with: its path, size and modification time (None: the
    default FMU's)."""
    from ..fmu import default_fmu_path

    chosen = Path(path) if path is not None else default_fmu_path()
    try:
        info = chosen.stat()
    except OSError:
        return (str(chosen),)
    return (str(chosen.resolve()), info.st_size, info.st_mtime_ns)


def _design(scenario: Scenario, vnet: float) -> tuple[float, str | None]:
    forcing = scenario.forcing
    from ..analysis.exact_feedforward import (solve_exact_feedforward, truncation_estimate,
                                              truncation_warning)

    with open_plant(scenario.fmu, parameters=scenario.model) as model_plant:
        if forcing.harmonics == "exact":
            return solve_exact_feedforward(vnet, forcing.omega, plant=model_plant,
                                           sign=defaults.FEEDFORWARD_SIGN).amplitude, None
        from ..analysis.feedforward import solve_feedforward

        sol = solve_feedforward(vnet, forcing.omega, harmonics=int(forcing.harmonics),
                                params=scenario.model, sign=defaults.FEEDFORWARD_SIGN)
        estimate, _ = truncation_estimate(sol, model_plant)
    warning = truncation_warning(estimate, sol.vnet, int(forcing.harmonics), sol.amplitude,
                                 'set [forcing] harmonics = "exact"')
    return sol.amplitude, warning


#: Bias nodes of a path scenario's averaged model (a cubic spline in T_b between them).
PATH_MAP_BIASES = 17
#: The map's bias range covers this multiple of the path's largest curvature.
PATH_MAP_CURVATURE_MARGIN = 1.5


def _path_follower(scenario: Scenario, amplitude: float):
    """The path follower of a [path] scenario and, with speeds, its scheduled feedforward."""
    from ..motion import PathFollower, ScheduledFeedforward, averaged_model, solve_bias

    settings = scenario.reference_path
    assert settings is not None
    heading = scenario.heading
    segment_amplitudes = (None if settings.speed is None
                          else [feedforward_amplitude(scenario, v) for v in settings.speed])
    model = None
    if settings.curvature_feedforward:
        amplitudes = sorted(set([amplitude] + (segment_amplitudes or [])))
        search = min(heading.torque_limit, max(abs(a) for a in amplitudes))
        kappa = settings.path.max_curvature() * PATH_MAP_CURVATURE_MARGIN
        with open_plant(scenario.fmu, parameters=scenario.model) as model_plant:
            reach = 0.0
            for a in amplitudes:
                if kappa == 0.0:
                    break
                try:
                    reach = max(reach, abs(solve_bias(a, scenario.forcing.omega, radius=1.0 / kappa,
                                                      torque_limit=search, plant=model_plant).bias))
                except HarnessError:
                    reach = search
            reach = reach if reach > 0.0 else 0.1 * search
            model = averaged_model(scenario.forcing.omega, amplitudes,
                                   np.linspace(-reach, reach, PATH_MAP_BIASES), plant=model_plant)
    follower = PathFollower(settings.path, model, amplitude, scenario.period,
                            scenario.model.wheel_offset, heading.kp, heading.kd, settings.lookahead,
                            heading.torque_limit, settings.curvature_feedforward, segment_amplitudes)
    feedforward = (None if segment_amplitudes is None
                   else ScheduledFeedforward(follower, scenario.forcing.omega))
    return follower, feedforward


def _first_line(exc: BaseException) -> str:
    text = str(exc)
    return text.splitlines()[0] if text.strip() else ""


@contextlib.contextmanager
def _naming_file(scenario: Scenario) -> Iterator[None]:
    """A HarnessError raised inside (the grid's cap, an unreachable vnet, a failing plant,
    a non-finite torque) names the scenario file: its message gets ``FILE: `` in front."""
    try:
        yield
    except HarnessError as exc:
        prefix = f"{scenario.file}: "
        if not str(exc).startswith(prefix) and len(exc.args) >= 1 and isinstance(exc.args[0], str):
            exc.args = (prefix + exc.args[0],) + exc.args[1:]
        raise


class _NamedLaw:
    """A scenario's ``"module:Class"`` law, whose ``command()`` must return a
    :class:`~harness.control.TorqueCommand`: anything else is a ControllerError naming the
    law (as the file wrote it) and the type returned."""

    def __init__(self, inner: Controller, law: str) -> None:
        self.inner, self.who = inner, f"heading.law {law!r}"
        self._command = inner.command

    def reset(self) -> None:
        self.inner.reset()

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        result = self._command(t, outputs, step)
        return result if type(result) is TorqueCommand else checked_command(result, self.who)

    def observations(self) -> Mapping[str, float]:
        return observations_of(self.inner)


def _custom_law(scenario: Scenario) -> Controller:
    law = scenario.heading.law
    fail = lambda problem: ScenarioError(f"{scenario.file}: heading.law: {problem}")  # noqa: E731
    cls = law_class(law, scenario.path.parent, fail)
    try:
        controller = cls(**scenario.heading.options)
    except INTERRUPTS:
        raise
    except BaseException as exc:   # SystemExit too: a user's code cannot end the command
        raise fail(f"{law}(**options) failed ({type(exc).__name__}: {_first_line(exc)})") from None
    if not (isinstance(controller, Controller) and callable(getattr(controller, "reset", None))
            and callable(getattr(controller, "command", None))):
        raise ScenarioError(f"{scenario.file}: heading.law: {law} is not a Controller "
                            "(needs reset() and command(t, outputs, step))")
    return _NamedLaw(controller, law)


def prepare(scenario: Scenario) -> ScenarioSetup:
    """Build the controllers and grid (solving the feedforward); nothing is run or written.

    Raises (each message naming the scenario file):
        ScenarioError: a custom law that cannot be built or is not a Controller; a grid
            over the step cap.
        FeedforwardError: the target v_net cannot be reached.
    """
    with _naming_file(scenario):
        return _prepare(scenario)


def _planned(scenario: Scenario) -> tuple[Scenario, Any]:
    """Plan a [plan] scenario (:func:`harness.motion.plan_path`) with the turning radius
    its torque limit allows at its amplitude (or the file's ``turning_radius``, not below
    that); the scenario returned carries the planned path as its [path]."""
    from dataclasses import replace

    from ..motion import minimum_turning_radius, plan_path
    from .spec import PathSettings

    settings = scenario.plan
    assert settings is not None
    amplitude = feedforward_amplitude(scenario)
    limit = scenario.heading.torque_limit
    minimum = None
    if math.isfinite(limit):
        with open_plant(scenario.fmu, parameters=scenario.model) as model_plant:
            minimum = minimum_turning_radius(amplitude, scenario.forcing.omega, limit,
                                             plant=model_plant)
    radius = settings.turning_radius if settings.turning_radius is not None else minimum
    assert radius is not None
    if minimum is not None and radius < minimum:
        raise ScenarioError(f"plan.turning_radius: {radius!r} m is below the minimum "
                            f"{minimum:.6g} m that heading.torque_limit = {limit:g} N m allows "
                            f"at A = {amplitude:.6g} N m")
    plan = plan_path(settings.start, settings.goal, turning_radius=radius,
                     obstacles=settings.obstacles, clearance=settings.clearance,
                     planner=settings.planner, time_limit=settings.time_limit, seed=settings.seed,
                     iterations=settings.iterations)
    followed = PathSettings("planned", plan.reference_path(), settings.lookahead,
                            settings.curvature_feedforward, None)
    return replace(scenario, reference_path=followed), plan


def _prepare(scenario: Scenario) -> ScenarioSetup:
    plan = None
    if scenario.plan is not None:
        scenario, plan = _planned(scenario)
    setup = _prepare_controllers(scenario)
    setup.plan = plan
    return setup


def _core(scenario: Scenario, law: str, amplitude: float, speed_loop: bool,
          observed: tuple[str, ...] | None = None):
    """The controller FMU's C core (:class:`~harness.control.core.ControllerCore`) for the
    scenario's law ``law`` (``"none"``: feedforward, speed loop and noise alone)."""
    from ..control.core import ControllerCore

    heading, forcing = scenario.heading, scenario.forcing
    waypoints = heading.waypoints if law == "pd" else None
    try:
        return ControllerCore(
            law=law, forcing_amplitude=amplitude, forcing_frequency=forcing.omega,
            communication_step=scenario.step, stop_time=scenario.duration, ki=heading.ki,
            kp=heading.kp, kd=heading.kd, torque_limit=heading.torque_limit,
            schedule=(None if waypoints or law == "none"
                      else (heading.reference or ((0.0, 0.0),))),
            waypoints=waypoints, acceptance_radius=heading.acceptance_radius,
            wheel_offset=scenario.model.wheel_offset,
            speed_gain=forcing.speed_gain if speed_loop else 0.0, speed_start=forcing.speed_start,
            target_vnet=forcing.vnet if forcing.vnet is not None else 1.0,
            torque_noise=scenario.torque_noise, seed=scenario.seed, observed=observed)
    except ControllerError as exc:
        raise ScenarioError(f"heading: {exc}") from None


def _prepare_controllers(scenario: Scenario) -> ScenarioSetup:
    """Every built-in law (feedforward, heading law, speed loop, noise) runs in the
    controller FMU's C core; a [path] follower or a "module:Class" heading law runs in
    Python beside it (the core then gives the feedforward, speed loop and noise)."""
    from ..control.core import core_breakpoints

    heading, forcing = scenario.heading, scenario.forcing
    period = scenario.period
    amplitude, warnings = feedforward_design(scenario)
    speed_loop = forcing.speed_gain > 0.0
    if scenario.reference_path is None and heading.law in LAWS:
        core = _core(scenario, heading.law, amplitude, speed_loop)
        breakpoints = core_breakpoints(heading.law, heading.reference or ((0.0, 0.0),), period,
                                       scenario.duration, speed_loop, bool(heading.waypoints))
        grid = communication_grid(scenario.duration, scenario.step, breakpoints=breakpoints)
        return ScenarioSetup(scenario, amplitude, core, None if heading.law == "none" else core,
                             None, grid, warnings=tuple(warnings))
    controller: Controller
    path_feedforward = None
    if scenario.reference_path is not None:
        controller, path_feedforward = _path_follower(scenario, amplitude)
    else:
        controller = SaturatedHeading(_custom_law(scenario), heading.torque_limit)
    noise: Controller | None = None
    if path_feedforward is not None:
        # the path's scheduled feedforward, with k T breakpoints; the core adds the noise only
        feedforward: Controller = path_feedforward
        breakpoints = [k * period for k in range(1, int(scenario.duration / period) + 1)]
        if scenario.torque_noise > 0.0:
            noise = _core(scenario, "none", 0.0, False, observed=("noise_torque",))
    else:
        feedforward = _core(scenario, "none", amplitude, speed_loop)
        breakpoints = core_breakpoints("none", None, period, scenario.duration, speed_loop, False)
    grid = communication_grid(scenario.duration, scenario.step, breakpoints=sorted(breakpoints))
    return ScenarioSetup(scenario, amplitude, feedforward, controller, noise, grid,
                         warnings=tuple(warnings))


def native_core(setup: ScenarioSetup):
    """The C core that runs every law of ``setup`` (:class:`ControllerCore`), or None when a
    part of it runs in Python (a [path] follower, a ``module:Class`` law)."""
    from ..control.core import ControllerCore

    core = setup.feedforward
    if (isinstance(core, ControllerCore) and setup.heading in (None, core)
            and setup.noise is None):
        return core
    return None


def choose_scenario_engine(setup: ScenarioSetup, engine: str | None, plant) -> str:
    """``engine`` checked (``native`` | ``python``), or (None) ``native`` where the C core runs
    every law, the plant is FMI 2.0 and the native master's library is there, else ``python``.
    ScenarioError if ``native`` is asked for and cannot run."""
    from ..native.master import default_library_path

    if engine is not None and engine not in defaults.TURN_ENGINES:
        raise ScenarioError(f"engine must be one of {', '.join(defaults.TURN_ENGINES)}, "
                            f"got {engine!r}")
    if engine == "python":
        return engine
    reason = None
    if native_core(setup) is None:
        reason = (f"heading.law {setup.scenario.heading.law!r} runs in Python"
                  if setup.scenario.reference_path is None else
                  "the path follower runs in Python")
    elif not plant.supports_input_derivatives:
        reason = f"the native engine needs an FMI 2.0 plant ({plant.path.name} is FMI 3.0)"
    elif not default_library_path().is_file():
        reason = f"the native master library is missing: {default_library_path()} (run ./build.sh)"
    if reason is None:
        return "native"
    if engine == "native":
        raise ScenarioError(f"{reason}; use --engine python")
    return "python"


def run_scenario(scenario: Scenario, setup: ScenarioSetup | None = None, *,
                 engine: str | None = None) -> ScenarioResult:
    """Run ``scenario`` through the FMU (its ``fmu`` or the default) on the [plant].

    ``engine``: ``"native"`` (the plant and the controller FMU's C core on the native master
    in one C call, :func:`harness.native.closed_loop.run_core_native`), ``"python"`` (the
    loop :func:`run_closed_loop`), or None: native where it can run
    (:func:`choose_scenario_engine`).  Both give the same run to round-off."""
    setup = setup if setup is not None else prepare(scenario)
    scenario = setup.scenario     # a [plan] scenario's carries its planned path
    custom = scenario.heading.law not in LAWS
    with _naming_file(scenario), open_plant(scenario.fmu, parameters=scenario.plant) as plant:
        chosen = choose_scenario_engine(setup, engine, plant)
        try:
            if chosen == "native":
                from ..native.closed_loop import run_core_native

                run = run_core_native(plant, native_core(setup), setup.grid,
                                      initial_state=setup.initial_state)
            else:
                run = run_closed_loop(plant, setup.controller, setup.grid,
                                      initial_state=setup.initial_state)
        except (HarnessError, *INTERRUPTS):
            raise
        except BaseException as exc:   # a user's "module:Class" law that raised (even SystemExit)
            if not custom:
                raise
            raise ControllerError(f"{scenario.file}: heading.law {scenario.heading.law!r} raised "
                                  f"{type(exc).__name__}: {_first_line(exc)}") from None
    with _naming_file(scenario):
        signals = _signals(setup, run)
        setup.input_derivatives = run.input_derivatives
        waypoints = scenario.heading.waypoints or ()
        reached = list(getattr(setup.heading, "reached_times", []))
        return ScenarioResult(scenario, run, signals, metrics(setup, signals, reached), waypoints)


def _heading_torque(setup: ScenarioSetup, run: ClosedLoopRun) -> NDArray[np.float64]:
    if setup.heading is None:
        return np.zeros(run.time.size)
    observed = run.observations.get("heading_torque")
    if observed is None:
        raise ControllerError("the heading law did not report heading_torque")
    return np.asarray(observed)


_MEANS = ("theta_mean", "x_mean", "y_mean")


def _period_means(setup: ScenarioSetup, run: ClosedLoopRun) -> tuple[NDArray[np.float64], ...]:
    """theta_bar [rad], x_bar, y_bar [m] at every point: the controller's own (the C core's
    outputs, recorded by either engine; a [path] follower's), else (a ``module:Class`` law
    that reports other means only) the window integrals of :class:`PeriodMeans` here.  The
    controller's slopes of x, y use the ``[model]`` wheel offset ``b``, the only one it knows."""
    observed = run.observations
    if all(name in observed for name in _MEANS):
        recorded = tuple(np.asarray(observed[name], dtype=float) for name in _MEANS)
        if all(np.all(np.isfinite(column)) for column in recorded):
            return recorded
    scenario, columns = setup.scenario, run.outputs
    means = PeriodMeans(scenario.period, scenario.model.wheel_offset)
    rows = np.array([[m.theta, m.x, m.y] for m in (
        means.update(t, {k: columns[k][i] for k in ("u", "omega", "theta", "x", "y")})
        for i, t in enumerate(run.time.tolist()))])
    return rows[:, 0], rows[:, 1], rows[:, 2]


def _signals(setup: ScenarioSetup, run: ClosedLoopRun) -> dict[str, NDArray[np.float64]]:
    """Every output, theta_bar/x_bar/y_bar, theta_r, the torques and the energy integrands."""
    scenario = setup.scenario
    columns = dict(run.outputs)
    means = _period_means(setup, run)
    reference = run.observations.get("theta_reference")
    if reference is None:
        schedule = scenario.heading.reference
        if schedule is not None and scenario.heading.law != "none":
            steps = ReferenceSchedule(schedule)   # its value() at every point, vectorised
            index = np.searchsorted(np.asarray(steps.times), run.time, side="right") - 1
            reference = np.asarray(steps.values)[np.maximum(index, 0)]
        else:
            reference = np.full(run.time.size, math.nan)
    p = scenario.plant
    omega_rate = (run.torque - p.mass * p.wheel_offset * columns["u"] * columns["omega"]) / p.alpha
    motor_torque = p.rotor_inertia * omega_rate - run.torque
    signals = {name: columns[name] for name in OUTPUT_NAMES}
    signals["torque_rate"], signals["torque_accel"] = run.torque_rate, run.torque_accel
    signals.update({
        "theta_mean": means[0], "x_mean": means[1], "y_mean": means[2],
        "theta_reference": np.asarray(reference, dtype=float),
        "heading_torque": _heading_torque(setup, run),
        "feedforward_torque": np.asarray(run.observations.get(
            "feedforward_torque", np.full(run.time.size, math.nan))),
        "torque": run.torque,
        "motor_power": motor_torque * columns["phi_dot"],
        "dissipation_power": p.damping * columns["u"] ** 2,
    })
    if "amplitude" in run.observations:
        signals["amplitude"] = np.asarray(run.observations["amplitude"])
    if "noise_torque" in run.observations:
        signals["noise_torque"] = np.asarray(run.observations["noise_torque"])
    if scenario.reference_path is not None and "path_x" in run.observations:
        # the follower's own projections of (x_bar, y_bar) at every point (PathFollower)
        for name in ("cross_track", "path_x", "path_y"):
            signals[name] = np.asarray(run.observations[name], dtype=float)
    elif scenario.reference_path is not None:
        window = getattr(setup.heading, "window", None)
        track = scenario.reference_path.path.track(signals["x_mean"].tolist(), signals["y_mean"].tolist(),
                                         window if window is not None else scenario.reference_path.lookahead)
        signals["cross_track"] = np.array([p.cross_track for p in track])
        signals["path_x"] = np.array([p.x for p in track])
        signals["path_y"] = np.array([p.y for p in track])
    return signals


def _last_step(scenario: Scenario) -> tuple[float, float, float] | None:
    if scenario.heading.law == "none" or scenario.heading.reference is None:
        return None
    return ReferenceSchedule(scenario.heading.reference).last_step()


def motor_work(scenario: Scenario, time, signals, input_derivatives: bool) -> float:
    """The rotor motor's work [J] (see the module notes;
    :func:`harness.simulation.metrics.motor_work`)."""
    return run_motor_work(time, signals, scenario.plant.rotor_inertia, input_derivatives)


def dissipated_energy(scenario: Scenario, time, signals) -> float:
    """int c u^2 dt [J]: trapezoid plus the Hermite end correction (u' from (6))."""
    p = scenario.plant
    u, w = signals["u"], signals["omega"]
    f = p.damping * u * u
    df = 2.0 * p.damping * u * (p.wheel_offset * w * w - p.damping / p.mass * u)
    h = np.diff(time)
    return math.fsum((h * 0.5 * (f[1:] + f[:-1]) + h * h * (df[:-1] - df[1:]) / 12.0).tolist())


def _plan_metrics(setup: ScenarioSetup, signals: Mapping[str, NDArray[np.float64]]) -> dict[str, Any]:
    """A [plan] scenario's metrics (see the module notes)."""
    scenario, plan = setup.scenario, setup.plan
    assert scenario.plan is not None
    approach = goal_approach(setup.grid, signals["x_mean"], signals["y_mean"], signals["theta_mean"],
                             scenario.plan.goal, scenario.heading.acceptance_radius, scenario.period)
    clearance = obstacle_clearance(signals["x"], signals["y"], scenario.plan.obstacles)
    return {"arrival_time": approach.arrival_time, "goal_error": approach.goal_error,
            "goal_heading_error": approach.goal_heading_error,
            "min_clearance": clearance if math.isfinite(clearance) else None,
            "path_length": plan.length, "planning_time": plan.planning_time,
            "plan_iterations": plan.iterations, "turning_radius": plan.turning_radius}


def metrics(setup: ScenarioSetup, signals: Mapping[str, NDArray[np.float64]],
            waypoint_times: list[float]) -> dict[str, Any]:
    """The metrics of issue 10 (see the module notes)."""
    scenario = setup.scenario
    time = setup.grid
    result: dict[str, Any] = run_metrics(
        time, signals, name=scenario.name, amplitude=setup.amplitude, period=scenario.period,
        wheel_offset=scenario.plant.wheel_offset, rotor_inertia=scenario.plant.rotor_inertia,
        last_step=_last_step(scenario), waypoint_times=waypoint_times,
        input_derivatives=setup.input_derivatives)
    result.update({
        "dissipated": dissipated_energy(scenario, time, signals),
        "warnings": list(setup.warnings),
    })
    if scenario.heading.waypoints is not None:
        result["waypoints_reached"] = len(waypoint_times)
        result["waypoints_total"] = len(scenario.heading.waypoints)
    if scenario.reference_path is not None:
        rms, largest = cross_track_stats(time, signals["cross_track"], scenario.period)
        result["cross_track_rms"], result["cross_track_max"] = rms, largest
    if setup.plan is not None:
        result.update(_plan_metrics(setup, signals))
    if "amplitude" in signals:
        result["amplitude_final"] = float(signals["amplitude"][-1])
    if scenario.forcing.vnet is not None:
        result["vnet_target"] = scenario.forcing.vnet
    return result
