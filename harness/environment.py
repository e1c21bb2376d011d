"""A Gymnasium environment of the sleigh FMU: :class:`SleighEnv` (``harness.SleighEnv``).

The environment drives the real plant FMU through :class:`harness.fmu.plant.Plant` (the
same wrapper :func:`harness.simulation.run_closed_loop` uses; one instance, reset between
episodes, closed by :meth:`SleighEnv.close`).  Two action modes (``action_mode``):

``"torque"``
    one action per communication step ``h`` (default 0.05 s): the rotor torque
    ``tau`` [N m] in ``[-torque_limit, torque_limit]``, held constant over the step.
``"forcing"``
    one action per forcing period ``T = 2 pi / Omega``: ``(A, T_I)``, the amplitude [N m]
    of the sinusoid and the constant heading torque [N m] of the paper's law (26),
    ``tau(t) = A sin(Omega t) + T_I`` over the period (sampled at ``N = round(T/h)``
    communication points; the FMI 2.0 plant integrates the quadratic through
    ``t, t + h/2, t + h`` of the sinusoid, as :class:`~harness.control.SinusoidalFeedforward`).

Observations (float64, :data:`OBSERVATION_NAMES`): the FMU's outputs ``u`` [m/s],
``omega`` [rad/s], ``theta`` [rad] (not wrapped), ``x``, ``y`` [m], ``phi_dot`` [rad/s],
then ``theta_mean`` [rad] and ``net_speed`` [m/s] over the trailing window ``W = N h``
(``= T`` in the forcing mode; from ``t = 0`` while ``t < W``), and ``heading_error``, the
wrapped ``theta_mean - target_heading`` in ``[-pi, pi)``.  ``theta_mean`` is the mean of the
cubic Hermite interpolant of ``theta`` (slopes ``omega``) and ``net_speed`` is the paper's
(12), ``|p(t) - p(t - W)| / W``.

Reward of a step of length ``dt`` (``h`` or ``T``)::

    r = -(dt / T) [ heading_error^2 + speed_weight (net_speed - target_speed)^2
                    + effort_weight mean_step(tau^2) ]

so that it is 0, its maximum, exactly when the window's mean heading and net speed are on
target and no torque is spent, and a forcing period collects the same reward in both
modes.  ``mean_step(tau^2)`` [N^2 m^2] is exact: ``tau^2`` in the torque mode,
``A^2/2 + T_I^2`` over a forcing period.  Episodes are never terminated; they are
truncated when the time reaches ``max_duration`` [s].

Registered with Gymnasium as ``harness/Sleigh-v0`` (:data:`ENV_ID`) when this module is
imported, so ``gymnasium.make("harness.environment:harness/Sleigh-v0", action_mode="forcing")``
works from a fresh interpreter.

``reset(seed=..., options=...)`` starts from rest at the origin with the heading drawn
uniformly in ``[-initial_heading_spread, initial_heading_spread]`` from the seeded
generator; ``options`` may give ``initial_state`` (a prefix of
``(u, omega, theta, x, y, phi, phi_dot)``), ``target_heading`` and ``target_speed``.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import gymnasium
import numpy as np
from gymnasium import spaces

from . import defaults
from .control.feedforward import sample_interpolating_derivatives
from .errors import InputError
from .fmu.plant import OUTPUT_NAMES, Plant, Tolerances, open_plant
from .parameters import SleighParameters

__all__ = ["SleighEnv", "OBSERVATION_NAMES", "ACTION_MODES", "ENV_ID", "heading_speed_reward"]

#: The observation vector's entries, in order (SI units).
OBSERVATION_NAMES = ("u", "omega", "theta", "x", "y", "phi_dot", "theta_mean", "net_speed",
                     "heading_error")
ACTION_MODES = ("torque", "forcing")
#: The environment's Gymnasium id.
ENV_ID = "harness/Sleigh-v0"
_OPTION_KEYS = ("initial_state", "target_heading", "target_speed")
_INDEX = {name: OUTPUT_NAMES.index(name) for name in OUTPUT_NAMES}


def _wrap(angle: float) -> float:
    """``angle`` [rad] wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def heading_speed_reward(heading_error: float, net_speed: float, target_speed: float,
                         mean_square_torque: float, step_fraction: float,
                         speed_weight: float, effort_weight: float) -> float:
    """The reward of one step (module docstring): ``-step_fraction [wrap(heading_error)^2
    + speed_weight (net_speed - target_speed)^2 + effort_weight mean_square_torque]``;
    ``step_fraction = dt / T``.  0 on target with no torque, negative otherwise."""
    return -step_fraction * (_wrap(heading_error) ** 2
                             + speed_weight * (net_speed - target_speed) ** 2
                             + effort_weight * mean_square_torque)


def _positive(name: str, value: float) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"SleighEnv {name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or number <= 0.0:
        raise InputError(f"SleighEnv {name} must be finite and > 0, got {value!r}")
    return number


def _finite(name: str, value: float, minimum: float | None = None) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"SleighEnv {name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or (minimum is not None and number < minimum):
        bound = "" if minimum is None else f" and >= {minimum:g}"
        raise InputError(f"SleighEnv {name} must be finite{bound}, got {value!r}")
    return number


class SleighEnv(gymnasium.Env):
    """The sleigh FMU as a Gymnasium environment (see the module docstring).

    Args:
        action_mode: ``"torque"`` (tau per communication step) or ``"forcing"``
            ((A, T_I) per forcing period).
        target_heading: heading to reach [rad]; target_speed: net speed (12) to reach [m/s].
        max_duration: episode length [s] (truncation).
        communication_step: ``h`` [s]; forcing_frequency: ``Omega`` [rad/s].
        torque_limit: bound of the torque action [N m]; amplitude_limit,
            heading_torque_limit: bounds of ``A`` and ``T_I`` [N m].
        speed_weight [s^2/m^2 rad^2], effort_weight [rad^2/(N m)^2]: the reward's weights.
        initial_heading_spread: half-width of the random initial heading [rad].
        fmu_path: the plant FMU (default: the packaged FMI 2.0 one), parameters, tolerances.
    """

    metadata = {"render_modes": []}

    def __init__(self, action_mode: str = "torque", *,
                 target_heading: float = defaults.HEADING_AFTER,
                 target_speed: float = defaults.TARGET_VNET,
                 max_duration: float = 100.0,
                 communication_step: float = defaults.COMMUNICATION_STEP,
                 forcing_frequency: float = defaults.FORCING_FREQUENCY,
                 torque_limit: float = 5.0, amplitude_limit: float = 3.0,
                 heading_torque_limit: float = 0.5,
                 speed_weight: float = 10.0, effort_weight: float = 0.01,
                 initial_heading_spread: float = math.pi / 4,
                 fmu_path: str | Path | None = None,
                 parameters: SleighParameters = SleighParameters(),
                 tolerances: Tolerances = Tolerances()) -> None:
        if action_mode not in ACTION_MODES:
            raise InputError(f"SleighEnv action_mode must be one of {', '.join(ACTION_MODES)}, "
                             f"got {action_mode!r}")
        self.action_mode = action_mode
        self.target_heading = _finite("target_heading", target_heading)
        self.target_speed = _finite("target_speed", target_speed, 0.0)
        self.max_duration = _positive("max_duration", max_duration)
        self.forcing_frequency = _positive("forcing_frequency", forcing_frequency)
        self.period = 2.0 * math.pi / self.forcing_frequency
        step = _positive("communication_step", communication_step)
        #: communication points per forcing period; the step is T / N (forcing mode) or h.
        self.points_per_period = max(1, round(self.period / step))
        self.communication_step = (self.period / self.points_per_period
                                   if action_mode == "forcing" else step)
        self.window = self.points_per_period * self.communication_step
        self.speed_weight = _finite("speed_weight", speed_weight, 0.0)
        self.effort_weight = _finite("effort_weight", effort_weight, 0.0)
        self.initial_heading_spread = _finite("initial_heading_spread", initial_heading_spread,
                                              0.0)
        if action_mode == "torque":
            limit = _positive("torque_limit", torque_limit)
            self.action_space = spaces.Box(-limit, limit, shape=(1,), dtype=np.float32)
        else:
            bounds = np.array([_positive("amplitude_limit", amplitude_limit),
                               _positive("heading_torque_limit", heading_torque_limit)],
                              dtype=np.float32)
            self.action_space = spaces.Box(-bounds, bounds, dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION_NAMES),),
                                            dtype=np.float64)
        self.plant: Plant = open_plant(fmu_path, parameters, tolerances)
        self._history: list[list[float]] = []  # (t, theta, omega, x, y) per point
        self._steps = 0
        self._episode_targets = (self.target_heading, self.target_speed)

    # -- gymnasium API ---------------------------------------------------------------------

    def reset(self, *, seed: int | None = None,
              options: Mapping[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = [key for key in options if key not in _OPTION_KEYS]
        if unknown:
            raise InputError(f"SleighEnv.reset: unknown option(s) {', '.join(map(repr, unknown))} "
                             f"(known: {', '.join(_OPTION_KEYS)})")
        heading = _finite("target_heading", options.get("target_heading", self.target_heading))
        speed = _finite("target_speed", options.get("target_speed", self.target_speed), 0.0)
        self._episode_targets = (heading, speed)
        if "initial_state" in options:
            initial = options["initial_state"]
        else:
            spread = self.initial_heading_spread
            initial = [0.0, 0.0, float(self.np_random.uniform(-spread, spread))]
        self.plant.reset(initial_state=initial)
        self._steps = 0
        self._history = []
        outputs = self.plant.read_outputs()
        self._record(outputs)
        return self._observation(outputs), self._info(outputs, 0.0)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        values = np.asarray(action, dtype=np.float64).reshape(-1)
        if values.shape != self.action_space.shape or not np.all(np.isfinite(values)):
            raise InputError(f"SleighEnv.step: action must be {self.action_space.shape[0]} "
                             f"finite number(s), got {action!r}")
        values = np.clip(values, self.action_space.low, self.action_space.high)
        if self.action_mode == "torque":
            torque = float(values[0])
            self.plant.step(self.communication_step, torque, 0.0, 0.0)
            self._steps += 1
            outputs = self.plant.read_outputs()
            self._record(outputs)
            mean_square, step_time = torque * torque, self.communication_step
        else:
            amplitude, heading_torque = float(values[0]), float(values[1])
            omega_f, h = self.forcing_frequency, self.communication_step

            def sinusoid(t: float) -> float:
                return amplitude * math.sin(omega_f * t)

            start = self._steps * h
            for k in range(self.points_per_period):
                t = start + k * h
                value, rate, accel = sample_interpolating_derivatives(sinusoid, t, h)
                self.plant.step(start + (k + 1) * h - self.plant.time, value + heading_torque,
                                rate, accel)
                self._steps += 1
                outputs = self.plant.read_outputs()
                self._record(outputs)
            mean_square = 0.5 * amplitude * amplitude + heading_torque * heading_torque
            step_time = self.period
        observation = self._observation(outputs)
        heading_error = float(observation[OBSERVATION_NAMES.index("heading_error")])
        net_speed = float(observation[OBSERVATION_NAMES.index("net_speed")])
        reward = heading_speed_reward(heading_error, net_speed, self._episode_targets[1],
                                      mean_square, step_time / self.period,
                                      self.speed_weight, self.effort_weight)
        truncated = self._time() >= self.max_duration - 1e-9 * self.max_duration
        return observation, reward, False, truncated, self._info(outputs, mean_square)

    def close(self) -> None:
        """Terminate and free the FMU instance (idempotent)."""
        plant = getattr(self, "plant", None)
        if plant is not None:
            plant.close()

    # -- helpers ---------------------------------------------------------------------------

    def _time(self) -> float:
        return self._steps * self.communication_step

    def _record(self, outputs: list[float]) -> None:
        self._history.append([self._time(), outputs[_INDEX["theta"]], outputs[_INDEX["omega"]],
                              outputs[_INDEX["x"]], outputs[_INDEX["y"]]])
        if len(self._history) > self.points_per_period + 1:
            del self._history[0]

    def _window(self) -> tuple[float, float]:
        """(theta_mean, net_speed) over the trailing window (the exact integral of the
        Hermite interpolant of theta, paper (12) for the speed)."""
        history = self._history
        first, last = history[0], history[-1]
        span = last[0] - first[0]
        if span <= 0.0:
            return last[1], 0.0
        integral = 0.0
        for a, b in zip(history, history[1:]):
            h = b[0] - a[0]
            integral += h * (a[1] + b[1]) / 2.0 + h * h * (a[2] - b[2]) / 12.0
        return integral / span, math.hypot(last[3] - first[3], last[4] - first[4]) / span

    def _observation(self, outputs: list[float]) -> np.ndarray:
        theta_mean, net_speed = self._window()
        return np.array([outputs[_INDEX["u"]], outputs[_INDEX["omega"]], outputs[_INDEX["theta"]],
                         outputs[_INDEX["x"]], outputs[_INDEX["y"]], outputs[_INDEX["phi_dot"]],
                         theta_mean, net_speed, _wrap(theta_mean - self._episode_targets[0])],
                        dtype=np.float64)

    def _info(self, outputs: list[float], mean_square_torque: float) -> dict[str, Any]:
        return {"time": self._time(), "outputs": dict(zip(OUTPUT_NAMES, outputs)),
                "mean_square_torque": mean_square_torque,
                "target_heading": self._episode_targets[0],
                "target_speed": self._episode_targets[1]}


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="harness.environment:SleighEnv")
