"""Simulation: communication grids, :func:`run_closed_loop` (the one stepping loop with a
controller), open-loop runs, the paper's turn and its metrics."""
from .grid import communication_grid
from .loop import ClosedLoopRun, checked_grid, run_closed_loop
from .metrics import net_speed_last_period, settling_time
from .open_loop import Trajectory, simulate_open_loop
from .turn import TurnConfig, TurnResult, run_turn

__all__ = ["communication_grid", "ClosedLoopRun", "checked_grid", "run_closed_loop",
           "net_speed_last_period", "settling_time", "Trajectory", "simulate_open_loop",
           "TurnConfig", "TurnResult", "run_turn"]
