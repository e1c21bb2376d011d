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

import time as clock
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SspError
from .masters import (LibcosimUnavailable, SystemRun, gauss_seidel_grid, load_system, run_fmpy,
                      run_harness, run_libcosim, turn_metrics)

__all__ = ["compare_masters", "python_loop_run"]


def python_loop_run(ssp_path: str | Path) -> tuple[np.ndarray, np.ndarray, float, int]:
    """``sleigh turn``'s Python loop (the controller FMU's C core as a Python controller,
    :class:`~harness.control.ControllerCore`, with the archive's controller parameters, over
    the plant FMU by :func:`~harness.simulation.run_closed_loop`) for the system's
    parameters: (time, theta_mean, seconds of the stepping loop, steps), on the grid of the
    harness master's Gauss-Seidel run, with the plant's bound mass, geometry, damping and
    tolerances (any archive: the turn's, or a scenario's of ``sleigh run --ssp``)."""
    from ..control import ControllerCore
    from ..fmu.plant import Tolerances, open_plant
    from ..parameters import SleighParameters
    from ..simulation.loop import run_closed_loop

    system, step = load_system(ssp_path, None)
    c = system.component("controller").parameters
    bound = system.component("plant").parameters
    grid = gauss_seidel_grid(system, step)
    parameters = SleighParameters(**{k: float(bound[k]) for k in ("m", "I", "I_r", "b", "c")
                                     if k in bound})
    tolerances = Tolerances(**{k: float(bound[k]) for k in ("rel_tol", "abs_tol") if k in bound})
    controller = ControllerCore.of_parameters(c, stop_time=float(grid[-1]),
                                              observed=("theta_mean",))
    try:
        with open_plant(parameters=parameters, tolerances=tolerances) as plant:
            start = clock.perf_counter()
            run = run_closed_loop(plant, controller, grid)
            seconds = clock.perf_counter() - start
    finally:
        controller.close()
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


def compare_masters(ssp_path: str | Path, *, fmpy: bool = True, libcosim: bool = True,
                    repeats: int = 3) -> dict[str, Any]:
    """Run every master on the archive ``repeats`` times, interleaved (one round runs each
    once); metrics and agreements from the first round, the cost per communication step as
    the median over the rounds.  libcosim, if libcosimpy is missing or does not import, is
    skipped: ``result["skipped"]`` maps it to the reason (the other masters still run)."""
    if repeats < 1:
        raise SspError(f"repeats must be >= 1, got {repeats!r}")
    load_system(ssp_path, None)  # every check before the first master runs
    costs: dict[str, list[float]] = {}
    skipped: dict[str, str] = {}
    first: dict[str, Any] | None = None
    for _ in range(repeats):
        grid, python_theta_mean, python_seconds, python_steps = python_loop_run(ssp_path)
        gs = run_harness(ssp_path, derivatives=True, exchange="gauss-seidel")
        zoh = run_harness(ssp_path, derivatives=False, exchange="gauss-seidel")
        jacobi = run_harness(ssp_path, exchange="jacobi")
        runs = [gs, zoh, jacobi]
        if libcosim:
            try:
                runs.append(run_libcosim(ssp_path))
            except LibcosimUnavailable as exc:   # skipped, with a note: the others still run
                skipped["libcosim"] = str(exc)
                libcosim = False
        if fmpy:
            runs.append(run_fmpy(ssp_path))
        costs.setdefault("python", []).append(python_seconds / python_steps * 1e6)
        for run in runs:
            costs.setdefault(_key(run), []).append(run.seconds_per_step * 1e6)
        if first is None:
            first = {"grid": grid, "python_theta_mean": python_theta_mean,
                     "python_steps": python_steps, "runs": runs}
    assert first is not None
    grid, python_theta_mean, runs = first["grid"], first["python_theta_mean"], first["runs"]
    gs, zoh, jacobi = runs[:3]
    by_master = {run.master: run for run in runs[3:]}
    if len(grid) != len(gs.time) or np.max(np.abs(grid - gs.time)) > 0.0:
        raise SspError("the harness master's grid is not sleigh turn's")
    agreements: dict[str, float] = {
        "harness_gauss_seidel_derivatives_vs_turn": float(
            np.max(np.abs(gs.signals["controller.theta_mean"] - python_theta_mean))),
        "harness_gauss_seidel_zoh_vs_turn": float(
            np.max(np.abs(zoh.signals["controller.theta_mean"] - python_theta_mean)))}
    if "libcosim" in by_master:
        cosim = by_master["libcosim"]
        agreements["harness_jacobi_vs_libcosim"] = _max_difference(jacobi, cosim)
        # libcosim's fixed grid lacks the two inserted kinks: compare on its own points.
        shared = np.isin(gs.time, cosim.time)
        agreements["libcosim_vs_turn"] = float(np.max(np.abs(
            cosim.signals["controller.theta_mean"][np.isin(cosim.time, gs.time)]
            - python_theta_mean[shared])))
    if "fmpy" in by_master:
        agreements["fmpy_vs_harness_jacobi"] = _max_difference(by_master["fmpy"], jacobi)
    rows = []
    for run in runs:
        row = _row(run)
        row["us_per_step"] = float(np.median(costs[_key(run)]))
        rows.append(row)
    return {"runs": rows, "repeats": repeats,
            "python_loop": {"master": "python controller (sleigh turn)",
                            "steps": first["python_steps"],
                            "us_per_step": float(np.median(costs["python"]))},
            "agreements": agreements, "skipped": skipped}


def _key(run: SystemRun) -> str:
    return f"{run.master}/{run.exchange}/{run.derivatives}"
