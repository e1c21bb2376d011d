"""Analysis harness for the dissipative Chaplygin sleigh (Fedonyuk & Tallapragada):
drive the FMU (FMI 2.0 or 3.0) in a closed loop with any controller, reproduce the paper.

The public API, re-exported here (imported on first use, so that ``import harness`` and
``sleigh --help`` stay fast)::

    from harness import Controller, TorqueCommand, run_closed_loop, open_plant

Subpackages, by concept: :mod:`harness.fmu` (the plant), :mod:`harness.analysis`
(harmonic balance, feedforward, limit cycles), :mod:`harness.control` (controllers),
:mod:`harness.simulation` (grids, the closed loop, the turn), :mod:`harness.sweeps`,
:mod:`harness.paper` (figures and report), :mod:`harness.cli`.
"""
from __future__ import annotations

import importlib
from typing import Any

#: public name -> module that defines it
_EXPORTS = {
    # errors and defaults
    "HarnessError": "harness.errors", "InputError": "harness.errors",
    "PlantError": "harness.errors", "SolverError": "harness.errors",
    "OutputError": "harness.errors", "RegressionError": "harness.errors",
    "ControllerError": "harness.errors", "ScenarioError": "harness.errors",
    "SweepError": "harness.errors", "LimitCycleError": "harness.errors",
    "HarmonicBalanceError": "harness.errors", "FeedforwardError": "harness.errors",
    "SleighParameters": "harness.parameters",
    # the plant
    "open_plant": "harness.fmu.plant", "Plant": "harness.fmu.plant",
    "Fmi2Plant": "harness.fmu.plant", "Fmi3Plant": "harness.fmu.plant",
    "ForcingSpec": "harness.fmu.plant", "Tolerances": "harness.fmu.plant",
    "default_fmu_path": "harness.fmu.plant", "OUTPUT_NAMES": "harness.fmu.plant",
    "STATE_NAMES": "harness.fmu.plant",
    # controllers
    "Controller": "harness.control.base", "TorqueCommand": "harness.control.base",
    "ZeroTorque": "harness.control.base", "SumOfControllers": "harness.control.base",
    "SinusoidalFeedforward": "harness.control.feedforward",
    "IntegralHeadingController": "harness.control.integral",
    "HeadingReference": "harness.control.integral",
    # simulation
    "run_closed_loop": "harness.simulation.loop", "ClosedLoopRun": "harness.simulation.loop",
    "communication_grid": "harness.simulation.grid",
    "simulate_open_loop": "harness.simulation.open_loop",
    "Trajectory": "harness.simulation.open_loop",
    "TurnConfig": "harness.simulation.turn", "TurnResult": "harness.simulation.turn",
    "run_turn": "harness.simulation.turn",
    # analysis
    "solve_harmonic_balance": "harness.analysis.harmonic_balance",
    "solve_feedforward": "harness.analysis.feedforward",
    "find_limit_cycle": "harness.analysis.limit_cycle",
    "continue_limit_cycle": "harness.analysis.continuation",
    "Branch": "harness.analysis.continuation",
    # motion (issue 19): paths, turning orbits, path following
    "PathError": "harness.errors", "polyline_path": "harness.motion.paths",
    "spline_path": "harness.motion.paths", "circle_path": "harness.motion.paths",
    "line_path": "harness.motion.paths", "turning_orbit": "harness.motion.turning",
    "solve_bias": "harness.motion.turning", "averaged_model": "harness.motion.turning",
    "PathFollower": "harness.motion.guidance",
    # sweeps
    "SweepGrid": "harness.sweeps.spec", "run_sweep": "harness.sweeps.run",
    "closed_path_amplitudes": "harness.sweeps.closed_paths",
    # scenario files (sleigh run)
    "load_scenario": "harness.scenarios.spec", "run_scenario": "harness.scenarios.run",
    "Scenario": "harness.scenarios.spec", "ScenarioResult": "harness.scenarios.run",
    # reinforcement learning
    "SleighEnv": "harness.environment",
    # planning and animation
    "PlanError": "harness.errors", "plan_path": "harness.motion.planning",
    "PlannedPath": "harness.motion.planning", "write_sleigh_gif": "harness.animation",
}

#: The version of the harness and its FMUs (also the distribution's: pyproject.toml reads it).
__version__ = "1.7.3"

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str) -> Any:
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'harness' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
