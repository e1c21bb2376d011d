"""Sweeps of the exact limit cycle over the forcing (paper Section 7): grid SPECs, the CSV
rows, the execution back-ends, the sweep itself and the closed-path search."""
from .closed_paths import closed_path_amplitudes
from .rows import CSV_COLUMNS, CSV_HEADER, SweepRow, read_rows
from .run import SweepResult, run_sweep
from .spec import SweepGrid, parse_spec

__all__ = ["closed_path_amplitudes", "CSV_COLUMNS", "CSV_HEADER", "SweepRow", "read_rows",
           "SweepResult", "run_sweep", "SweepGrid", "parse_spec"]
