"""The native engine of ``sleigh run``: a plant and the controller FMU's C core
(:class:`~harness.control.core.ControllerCore`), an FMI 2.0 plant, co-simulated by the native master in one C
call (:func:`~harness.native.master.run_master`, Gauss-Seidel), returned as the
:class:`~harness.simulation.loop.ClosedLoopRun` the Python loop
(:func:`~harness.simulation.loop.run_closed_loop`) gives for the same plant, core and grid.

The exchange at each communication point ``t_k`` is the Python loop's: the plant's outputs
``theta, omega, x, y, u`` into the controller, its ``tau`` with the output derivatives of
orders 1 and 2 into the plant, then both step to ``t_{k+1}``.  So both engines make the same FMI calls
with the same values, and their runs agree to round-off (a test holds every shipped
scenario's period-mean heading to 1e-9 rad and its waypoint times exactly).

The waypoint times: the native master records Real outputs only, so the times are found
from the recorded period means ``x_mean, y_mean`` by the core's own acceptance rule
(``fmu/src/controller/controller_core.c``: while waypoint ``k`` is within ``acceptance_radius``
of ``(x_bar, y_bar)``, ``k`` is reached at that point).
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import ControllerError, PlantError
from ..fmu.plant import OUTPUT_NAMES, ForcingSpec
from ..simulation.loop import ClosedLoopRun, checked_grid
from .master import MasterConnection, MasterFailure, MasterInstance, fmi2_api, run_master

__all__ = ["run_core_native", "CORE_INPUTS", "waypoint_times"]

#: The controller inputs taken from the plant output of the same name.
CORE_INPUTS = ("theta", "omega", "x", "y", "u")


def waypoint_times(time: NDArray[np.float64], x_mean: NDArray[np.float64],
                   y_mean: NDArray[np.float64], waypoints: Sequence[Sequence[float]],
                   acceptance_radius: float) -> list[float]:
    """The times [s] the waypoints were reached (see the module notes)."""
    reached: list[float] = []
    k = 0
    for t, x, y in zip(time.tolist(), x_mean.tolist(), y_mean.tolist()):
        while k < len(waypoints) and math.hypot(x - waypoints[k][0],
                                                y - waypoints[k][1]) < acceptance_radius:
            reached.append(float(t))
            k += 1
    return reached


def run_core_native(plant: Any, core: Any, grid: Any, *,
                    initial_state: Sequence[float] | None = None,
                    library: str | None = None) -> ClosedLoopRun:
    """``plant`` (an FMI 2.0 :class:`~harness.fmu.plant.Plant`) under ``core`` (a
    :class:`~harness.control.core.ControllerCore`) over ``grid`` [s] on the native master.

    The plant is reset at ``grid[0]`` (``initial_state`` or rest, no built-in forcing) and so
    is the core.  Raises PlantError or ControllerError (one line, the FMU's own message)."""
    from ..control.core import _OUTPUTS

    points = checked_grid(grid)
    if not plant.supports_input_derivatives:
        # the master records the derivatives it hands over, and an FMI 3.0 plant takes none:
        # its run would lose the torque's rate and acceleration the Python engine records
        raise ControllerError(f"the native engine needs an FMI 2.0 plant ({plant.path.name} is "
                              f"FMI {plant.fmi_version}); use --engine python")
    plant.reset(initial_state=initial_state, forcing=ForcingSpec(), start_time=float(points[0]))
    core.reset()
    slave = core.slave
    instances = [MasterInstance(fmi2_api(plant._fmu.dll),
                                plant._fmu.component, [plant.vr[n] for n in OUTPUT_NAMES]),
                 MasterInstance(fmi2_api(slave.fmu.dll), slave.fmu.component,
                                list(slave.vrs(_OUTPUTS)))]
    connections = [MasterConnection(0, plant.vr[name], 1, slave.vrs([name])[0], False)
                   for name in CORE_INPUTS]
    connections.append(MasterConnection(1, slave.vrs(["tau"])[0], 0, plant.vr["tau"], True, True))
    try:
        run = run_master(instances, connections, points, library=library)
    except MasterFailure as failure:
        if failure.status < 0:
            raise
        where = failure.where()
        if failure.instance == 0:
            message, plant._failure_message = plant._failure_message, None
            raise PlantError(f"the native engine: plant {where}: {message or 'no message'}",
                             function=failure.call, status=failure.status_name) from None
        message, slave._message = slave._message, None
        raise ControllerError(f"the native engine: controller {where}: "
                              f"{message or 'no message'}") from None
    plant.time = float(points[-1])
    rows, observed_rows = run.records
    column = {name: observed_rows[:, i] for i, name in enumerate(_OUTPUTS)}
    observations = {name: column[name].copy() for name, _ in core._observed}
    if core.waypoints:
        core.reached_times = waypoint_times(points, column["x_mean"], column["y_mean"],
                                            core.waypoints, float(core.parameters["acceptance_radius"]))
        counts = np.searchsorted(np.asarray(core.reached_times), points, side="right")
        observations["waypoint_index"] = counts.astype(float)
    rates = run.derivatives[:, len(CORE_INPUTS), :]
    outputs = {name: rows[:, i].copy() for i, name in enumerate(OUTPUT_NAMES)}
    return ClosedLoopRun(time=points, outputs=outputs, torque=column["tau"].copy(),
                         torque_rate=rates[:, 0].copy(), torque_accel=rates[:, 1].copy(),
                         observations=observations,
                         input_derivatives=plant.supports_input_derivatives)
