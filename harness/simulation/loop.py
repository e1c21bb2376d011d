"""The one stepping loop with a controller: :func:`run_closed_loop`.

Every closed-loop scenario of the harness (the paper's turn, the benchmarks, user
controllers) is this loop; open-loop runs use it too, with ``controller=None`` (the plant's
controller-free sampling).  At each communication point ``t_k`` it reads the FMU's outputs,
asks the controller for the torque (:class:`~harness.control.TorqueCommand`) valid over the
coming step ``h_k = t_{k+1} - t_k``, hands value, rate and acceleration to the plant (an FMI
2.0 plant integrates their Taylor polynomial; an FMI 3.0 plant holds the value) and steps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..control.base import Controller, TorqueCommand, checked_command
from ..errors import ControllerError, InputError
from ..fmu.plant import OUTPUT_NAMES, ForcingSpec, Plant

__all__ = ["ClosedLoopRun", "run_closed_loop", "checked_grid"]


@dataclass(frozen=True, eq=False)
class ClosedLoopRun:
    """A closed-loop run sampled at the communication points.

    Attributes:
        time: the communication points [s], shape (n,).
        outputs: every FMU output by name (``u, omega, theta, x, y, phi, phi_dot,
            kinetic_energy, constraint_force``), arrays of shape (n,), SI units.
        torque, torque_rate, torque_accel: the commanded torque [N m] and its derivatives
            at each point (the values handed to the plant; zeros without a controller).
        observations: the controller's ``observations()`` at each point, by name.
        input_derivatives: whether the plant integrated the torque's Taylor polynomial
            (FMI 2.0) or held it over each step (FMI 3.0).
    """

    time: NDArray[np.float64]
    outputs: Mapping[str, NDArray[np.float64]]
    torque: NDArray[np.float64]
    torque_rate: NDArray[np.float64]
    torque_accel: NDArray[np.float64]
    observations: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    input_derivatives: bool = True


def checked_grid(grid: ArrayLike) -> NDArray[np.float64]:
    """``grid`` as a float array, or InputError unless it is 1-D, finite and increasing."""
    try:
        points = np.asarray(grid, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"grid must be numbers, got {grid!r}") from None
    if points.ndim != 1 or points.size == 0:
        raise InputError(f"grid must be a non-empty 1-D sequence of times, shape {points.shape}")
    if not np.all(np.isfinite(points)):
        raise InputError("grid has a non-finite time")
    steps = np.diff(points)
    if np.any(steps <= 0.0):
        k = int(np.flatnonzero(steps <= 0.0)[0])
        raise InputError(f"grid times must increase: {points[k + 1]!r} after {points[k]!r}")
    return points


def run_closed_loop(plant: Plant, controller: Controller | None, grid: ArrayLike, *,
                    initial_state: Sequence[float] | None = None,
                    forcing: ForcingSpec = ForcingSpec()) -> ClosedLoopRun:
    """Run ``plant`` under ``controller`` over the communication points ``grid`` [s].

    The plant is reset (parameters as it was opened with, ``initial_state`` or rest,
    ``forcing`` as its built-in torque, start time ``grid[0]``) and so is the controller.
    ``controller=None`` applies no external torque (open loop under ``forcing``).

    Raises:
        InputError: a bad grid.  ControllerError: not a Controller, or a non-finite command.
        PlantError: the FMU failed (its own message).
    """
    points_array = checked_grid(grid)
    count = points_array.size
    plant.reset(initial_state=initial_state, forcing=forcing, start_time=float(points_array[0]))
    torque = np.zeros(count)
    torque_rate = np.zeros(count)
    torque_accel = np.zeros(count)
    if controller is None:
        rows = plant.sample(points_array)
        return _run(points_array, rows, torque, torque_rate, torque_accel, {},
                    plant.supports_input_derivatives)
    if not isinstance(controller, Controller):
        raise ControllerError(f"{type(controller).__name__} is not a Controller "
                              "(needs reset() and command(t, outputs, step))")
    controller.reset()
    rows: list[list[float]] = []
    commands: list[tuple[float, float, float]] = []
    observe = getattr(controller, "observations", None)
    observed_rows: list[Mapping[str, float]] = []
    points = points_array.tolist()
    read, step, command, names, isfinite = (plant.read_outputs, plant.step, controller.command,
                                            OUTPUT_NAMES, math.isfinite)
    last = count - 1
    for k, t in enumerate(points):
        values = read()
        rows.append(values)
        h = points[k + 1] - t if k < last else 0.0
        torque_command = command(t, dict(zip(names, values)), h)
        if type(torque_command) is not TorqueCommand:
            torque_command = checked_command(torque_command, type(controller).__name__)
        value, rate, accel = torque_command.value, torque_command.rate, torque_command.accel
        if not isfinite(value + rate + accel):  # any inf or NaN makes the sum non-finite
            raise ControllerError(f"{type(controller).__name__} commanded a non-finite torque "
                                  f"at t = {t!r}: ({value!r}, {rate!r}, {accel!r})")
        commands.append((value, rate, accel))
        if observe is not None:
            observed_rows.append(observe())
        if h > 0.0:
            step(points[k + 1] - plant.time, value, rate, accel)
    torques = np.array(commands)
    observed: dict[str, NDArray[np.float64]] = {}
    for k, row in enumerate(observed_rows):
        for name, observed_value in row.items():
            if name not in observed:
                observed[name] = np.full(count, math.nan)
            observed[name][k] = observed_value
    return _run(points_array, np.array(rows), torques[:, 0].copy(), torques[:, 1].copy(),
                torques[:, 2].copy(), observed, plant.supports_input_derivatives)


def _run(time, rows, torque, torque_rate, torque_accel, observed, derivatives) -> ClosedLoopRun:
    outputs = {name: rows[:, i].copy() for i, name in enumerate(OUTPUT_NAMES)}
    return ClosedLoopRun(time=time, outputs=outputs, torque=torque, torque_rate=torque_rate,
                         torque_accel=torque_accel, observations=observed,
                         input_derivatives=derivatives)
