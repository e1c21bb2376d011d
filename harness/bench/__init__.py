"""Benchmarks (``sleigh bench``): the suite and its table (:mod:`.suite`: the FMU closed loop
against pure Python, the harness's cost per step), the closed loop against the same loop in C
and the start-up of whole processes (:mod:`.closed_loop`), and the sweep's shooting against
the same shooting in C, its scaling, Dask and the C floor (:mod:`.sweep`).  The C reference
loops they compile at run time are package data beside them (``harness/bench/c/``)."""
from .closed_loop import closed_loop_against_c, speed_table, startup_times
from .suite import BenchConfig, ScipyTurn, format_table, integrate_turn_scipy, run_benchmarks
from .sweep import (SCALING_COUNTS, FloorRun, ShootingFloor, dask_efficiency, fig9_points,
                    shooting_against_c, sweep_against_floor, sweep_floor_table, sweep_scaling,
                    sweep_speed_table)

__all__ = ["BenchConfig", "run_benchmarks", "format_table", "ScipyTurn", "integrate_turn_scipy",
           "closed_loop_against_c", "startup_times", "speed_table", "fig9_points",
           "shooting_against_c", "sweep_scaling", "dask_efficiency", "sweep_speed_table",
           "SCALING_COUNTS", "FloorRun", "ShootingFloor", "sweep_against_floor",
           "sweep_floor_table"]
