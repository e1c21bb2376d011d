"""Every master on one SSP system, side by side in one process: metrics, agreements and
the cost per communication step against the Python-controller loop of ``sleigh turn``.

The agreements (max over the run of |delta theta_mean|, rad):
  * harness master, Gauss-Seidel, with derivatives  vs  ``sleigh turn`` (same arithmetic);
  * harness master, Jacobi (libcosim's exchange)    vs  libcosim;
  * fmpy's simulate_ssp (Jacobi, t += h)            vs  the harness master's Jacobi;
  * libcosim vs ``sleigh turn``, and the harness master without derivatives vs ``sleigh
    turn``: the effect of the step-delayed exchange and of the zero-order hold.
"""
from __future__ import annotations

import math
import time as clock
from pathlib import Path
from typing import Any

import numpy as np

from .. import defaults
from ..errors import SspError
from .masters import SystemRun, run_fmpy, run_harness, run_libcosim, turn_metrics
from .ssp import read_ssp

__all__ = ["compare_masters", "python_loop_run"]


def python_loop_run(ssp_path: str | Path) -> tuple[np.ndarray, np.ndarray, float, int]:
    """``sleigh turn``'s loop (Python controllers over the plant FMU) for the system's
    parameters: (time, theta_mean, seconds of the stepping loop, steps)."""
    from ..control import (HeadingReference, IntegralHeadingController,
                           SinusoidalFeedforward, SumOfControllers)
    from ..fmu.plant import open_plant
    from ..simulation.grid import communication_grid
    from ..simulation.loop import run_closed_loop

    system = read_ssp(ssp_path)
    c = system.component("controller").parameters
    period = 2.0 * math.pi / float(c["forcing_frequency"])
    step = system.step or defaults.COMMUNICATION_STEP
    turn = float(c["turn_time"])
    grid = communication_grid(system.stop_time - system.start_time, step,
                              breakpoints=(turn, turn + period))
    controller = SumOfControllers([
        SinusoidalFeedforward(float(c["forcing_amplitude"]), float(c["forcing_frequency"])),
        IntegralHeadingController(float(c["ki"]), period, HeadingReference(
            float(c["heading_before"]), float(c["heading_after"]), turn))])
    with open_plant() as plant:
        start = clock.perf_counter()
        run = run_closed_loop(plant, controller, grid)
        seconds = clock.perf_counter() - start
    return grid, run.observations["theta_mean"], seconds, len(grid) - 1


def _max_difference(a: SystemRun, b: SystemRun) -> float:
    if len(a.time) != len(b.time) or np.max(np.abs(a.time - b.time)) > 1e-9 * max(1.0, a.time[-1]):
        raise SspError(f"{a.master} and {b.master} ran on different grids")
    return float(np.max(np.abs(a.signals["controller.theta_mean"]
                               - b.signals["controller.theta_mean"])))


def _row(run: SystemRun) -> dict[str, Any]:
    row: dict[str, Any] = {"master": run.master, "exchange": run.exchange,
                           "derivatives": run.derivatives, "steps": run.steps,
                           "us_per_step": run.seconds_per_step * 1e6}
    row.update(turn_metrics(run))
    return row


def compare_masters(ssp_path: str | Path, *, fmpy: bool = True,
                    libcosim: bool = True) -> dict[str, Any]:
    """Run every master on the archive; metrics, agreements and costs as one dict."""
    grid, python_theta_mean, python_seconds, python_steps = python_loop_run(ssp_path)
    gs = run_harness(ssp_path, derivatives=True, exchange="gauss-seidel")
    zoh = run_harness(ssp_path, derivatives=False, exchange="gauss-seidel")
    jacobi = run_harness(ssp_path, exchange="jacobi")
    runs = [gs, zoh, jacobi]
    agreements: dict[str, float] = {}
    if len(grid) != len(gs.time) or np.max(np.abs(grid - gs.time)) > 0.0:
        raise SspError("the harness master's grid is not sleigh turn's")
    agreements["harness_gauss_seidel_derivatives_vs_turn"] = float(
        np.max(np.abs(gs.signals["controller.theta_mean"] - python_theta_mean)))
    agreements["harness_gauss_seidel_zoh_vs_turn"] = float(
        np.max(np.abs(zoh.signals["controller.theta_mean"] - python_theta_mean)))
    if libcosim:
        cosim = run_libcosim(ssp_path)
        runs.append(cosim)
        agreements["harness_jacobi_vs_libcosim"] = _max_difference(jacobi, cosim)
        # libcosim's fixed grid lacks the two inserted kinks: compare on its own points.
        shared = np.isin(gs.time, cosim.time)
        agreements["libcosim_vs_turn"] = float(np.max(np.abs(
            cosim.signals["controller.theta_mean"][np.isin(cosim.time, gs.time)]
            - python_theta_mean[shared])))
    if fmpy:
        fm = run_fmpy(ssp_path)
        runs.append(fm)
        agreements["fmpy_vs_harness_jacobi"] = _max_difference(fm, jacobi)
    return {"runs": [_row(run) for run in runs],
            "python_loop": {"master": "python controller (sleigh turn)", "steps": python_steps,
                            "us_per_step": python_seconds / python_steps * 1e6},
            "agreements": agreements}
