"""Speed against C: the harness's closed loop beside the same algorithm written in C over the
same FMU binary, and the start-up of whole ``sleigh`` processes (part of ``sleigh bench``).

* ``closed_loop``: the paper's turn (300 s, h = 0.05 s, 6001 points), per communication
  step: :func:`harness.simulation.run_turn` against ``fmu/tests_c/turn_loop.c`` (compiled
  here with the system C compiler and fmpy's FMI headers, run on the ``.so`` unpacked from
  the same FMU).  Runs are interleaved (Python, C, Python, C, ...) so that both see the same
  machine load; medians are reported with the load average.  The C loop's final
  period-mean heading is compared with the harness's (they agree to ~1e-14 rad).
* ``startup``: wall time of ``python -m harness turn --json`` and ``--help`` as whole
  processes (median), against the targets 0.4 s and 0.2 s.

Targets (issue 13): closed loop <= 3x the C loop per step.
"""
from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from .errors import HarnessError
from .fmu.plant import open_plant
from .simulation.grid import communication_grid
from .simulation.turn import TurnConfig, run_turn

__all__ = ["closed_loop_against_c", "startup_times", "speed_table", "TARGET_RATIO",
           "TARGET_TURN_S", "TARGET_HELP_S"]

TARGET_RATIO = 3.0
TARGET_TURN_S = 0.4
TARGET_HELP_S = 0.2
C_SOURCE = Path(__file__).resolve().parents[1] / "fmu" / "tests_c" / "turn_loop.c"


def _compile(folder: Path) -> Path:
    """The C turn loop, built from the repository's source with fmpy's FMI headers."""
    import fmpy

    if not C_SOURCE.is_file():
        raise HarnessError(f"the C turn loop needs the source tree ({C_SOURCE} not found)")
    compiler = os.environ.get("CC", "cc")
    if shutil.which(compiler) is None:
        raise HarnessError(f"no C compiler {compiler!r} for the C turn loop")
    headers = Path(fmpy.__file__).parent / "c-code"
    binary = folder / "turn_loop"
    subprocess.run([compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{headers}",
                    "-o", str(binary), str(C_SOURCE), "-ldl", "-lm"], check=True,
                   capture_output=True)
    return binary


def closed_loop_against_c(fmu_path: str | Path, amplitude: float, repeats: int = 5,
                          config: TurnConfig = TurnConfig()) -> dict[str, Any]:
    """Per-step cost of the turn, harness vs C over the same .so, interleaved medians [us]."""
    config = TurnConfig(ki=config.ki, turn_time=config.turn_time, duration=config.duration,
                        forcing_frequency=config.forcing_frequency, step=config.step,
                        heading_after=config.heading_after, amplitude=amplitude)
    grid = communication_grid(config.duration, config.step,
                              breakpoints=(config.turn_time, config.turn_time + config.period))
    steps = grid.size - 1
    with tempfile.TemporaryDirectory(prefix="sleigh-speed-") as tmp, \
            open_plant(fmu_path) as plant:
        folder = Path(tmp)
        binary = _compile(folder)
        grid.astype("<f8").tofile(folder / "grid.bin")
        library = plant._binary_path()
        vr = plant.vr
        command = [str(binary), str(library), plant.model_description.guid,
                   str(folder / "grid.bin"), repr(amplitude), repr(config.ki),
                   repr(config.forcing_frequency), repr(config.turn_time),
                   repr(config.heading_after), "1", str(vr["tau"]), str(vr["theta"]),
                   str(vr["omega"])]
        python_us, c_us = [], []
        run = run_turn(config, plant=plant)  # warm-up
        c_result: dict[str, Any] = {}
        for _ in range(repeats):
            start = time.perf_counter()
            run = run_turn(config, plant=plant)
            python_us.append((time.perf_counter() - start) / steps * 1e6)
            done = subprocess.run(command, capture_output=True, text=True)
            if done.returncode != 0:
                raise HarnessError(f"the C turn loop failed: {done.stderr.strip()}")
            c_result = json.loads(done.stdout)
            c_us.append(float(c_result["median_us"]))
    harness_median, c_median = statistics.median(python_us), statistics.median(c_us)
    return {"steps": steps, "harness_us": harness_median, "c_us": c_median,
            "ratio": harness_median / c_median, "target_ratio": TARGET_RATIO,
            "harness_samples_us": python_us, "c_samples_us": c_us,
            "theta_mean_difference_rad": abs(float(c_result["theta_mean_final"])
                                             - float(run.theta_mean[-1])),
            "load_average": os.getloadavg()}


def _process_seconds(arguments: list[str], repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "harness", *arguments], check=True,
                       capture_output=True)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def startup_times(fmu_path: str | Path, repeats: int = 5) -> dict[str, Any]:
    """Whole-process wall times of ``sleigh turn --json`` and ``sleigh --help`` [s]."""
    turn = _process_seconds(["turn", "--fmu", str(fmu_path), "--json"], repeats)
    help_ = _process_seconds(["--help"], repeats)
    return {"turn_json_s": turn, "turn_target_s": TARGET_TURN_S,
            "help_s": help_, "help_target_s": TARGET_HELP_S,
            "load_average": os.getloadavg(), "repeats": repeats}


def speed_table(closed_loop: dict[str, Any], startup: dict[str, Any]) -> list[str]:
    """Lines for ``sleigh bench``: measured vs target vs the C loop."""
    load = ", ".join(f"{v:.2f}" for v in closed_loop["load_average"])
    return [
        f"speed against C (issue 13), load average {load}",
        f"{'  closed loop per step, harness':<44}{closed_loop['harness_us']:9.2f} us",
        f"{'  closed loop per step, C over the same .so':<44}{closed_loop['c_us']:9.2f} us",
        f"{'  ratio harness / C (target <= 3)':<44}{closed_loop['ratio']:9.2f}",
        f"{'  |theta_mean(end)| harness - C':<44}{closed_loop['theta_mean_difference_rad']:9.1e} rad",
        f"{'  sleigh turn --json, whole process':<44}{startup['turn_json_s']:9.3f} s "
        f"(target {startup['turn_target_s']:g} s)",
        f"{'  sleigh --help, whole process':<44}{startup['help_s']:9.3f} s "
        f"(target {startup['help_target_s']:g} s)",
    ]
