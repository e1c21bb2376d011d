"""Speed against C: the harness's closed loop beside the same algorithm written in C over the
same FMU binary, and the start-up of whole ``sleigh`` processes (part of ``sleigh bench``).

* ``closed_loop``: the paper's turn (300 s, h = 0.05 s, 6001 steps), per communication
  step, three ways over the same FMU: :func:`harness.simulation.run_turn` on the Python
  engine (the Python controllers, ``harness_us``), on the native engine (the controller
  FMU and the plant stepped by the native master of :mod:`harness.native`, ``native_us``:
  the whole ``run_turn`` call, resets and metrics included; ``native_master_us``: the one C
  call of the loop alone), and ``harness/bench/c/turn_loop.c`` (compiled here with the system C
  compiler and fmpy's FMI headers, run on the ``.so`` unpacked from the same FMU,
  ``c_us``).  Runs are interleaved (Python, native, C, Python, ...) so that all see the
  same machine load; medians are reported with the load average before and after.  The C
  loop's and the native engine's final period-mean heading are compared with the Python
  engine's.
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
from importlib import resources
from pathlib import Path
from typing import Any, Sequence

from ..errors import HarnessError
from ..fmu.plant import OUTPUT_NAMES, open_plant
from ..simulation.grid import turn_grid
from ..simulation.turn import TurnConfig, controller_values, run_turn

__all__ = ["closed_loop_against_c", "startup_times", "speed_table", "TARGET_RATIO",
           "TARGET_TURN_S", "TARGET_HELP_S"]

TARGET_RATIO = 3.0
TARGET_TURN_S = 0.4
TARGET_HELP_S = 0.2
#: The C sources of the bench's reference loops: package data (shipped in the wheel), compiled
#: at run time with the system C compiler (``$CC``, else ``cc``) and fmpy's FMI headers.
C_SOURCE_FOLDER = Path(str(resources.files("harness") / "bench" / "c"))
C_SOURCE = C_SOURCE_FOLDER / "turn_loop.c"


def check_reference_loops(*sources: Path) -> Path:
    """The FMI headers folder, once the C reference loops ``sources`` (default: both of the
    bench's) and a C compiler are found; HarnessError with one line before any work if not
    (``sleigh bench`` calls it first)."""
    import fmpy

    for source in sources or (C_SOURCE, C_SOURCE_FOLDER / "shooting_loop.c"):
        if not source.is_file():
            raise HarnessError(f"the C reference loop {source} is not there (reinstall the "
                               "harness)")
    compiler = os.environ.get("CC", "cc")
    if shutil.which(compiler) is None:
        raise HarnessError(f"sleigh bench compares with C loops it compiles: no C compiler "
                           f"{compiler!r} found (install one, or set $CC)")
    headers = Path(fmpy.__file__).parent / "c-code"
    if not (headers / "fmi2Functions.h").is_file():
        raise HarnessError(f"fmpy's FMI headers are not there ({headers}): the C reference "
                           "loops cannot be compiled")
    return headers


def compile_reference_loop(source: Path, folder: Path, extra_sources: Sequence[Path] = (),
                           include: Path | None = None) -> Path:
    """A C reference loop of the bench (``harness/bench/c/*.c``), built into ``folder``
    with the system C compiler and fmpy's FMI headers (and ``extra_sources``, e.g. the FMU's
    own model sources, with their folder ``include``); HarnessError with one line if it
    cannot be."""
    headers = check_reference_loops(source)
    compiler = os.environ.get("CC", "cc")
    binary = folder / source.stem
    includes = [f"-I{include}"] if include is not None else []
    done = subprocess.run([compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror",
                           f"-I{headers}", *includes, "-o", str(binary), str(source),
                           *(str(s) for s in extra_sources), "-ldl", "-lm"],
                          capture_output=True, text=True)
    if done.returncode != 0:
        lines = done.stderr.strip().splitlines() or ["no message"]
        raise HarnessError(f"compiling {source.name} failed: {lines[0]}")
    return binary


def _native_runner(plant, config: TurnConfig, grid) -> tuple[Any, Any]:
    """(controller FMU or None, a closure timing the native master's C call alone [s])."""
    from ..native.master import ControllerFmu, native_available, run_native

    if not native_available():
        return None, None
    controller = ControllerFmu()
    values = controller_values(config, float(config.amplitude))

    def master_seconds() -> float:
        plant.reset(start_time=float(grid[0]))
        controller.initialize(float(grid[0]), values, float(grid[-1]))
        start = time.perf_counter()
        run_native(plant, controller, grid, OUTPUT_NAMES)
        return time.perf_counter() - start

    return controller, master_seconds


def closed_loop_against_c(fmu_path: str | Path, amplitude: float, repeats: int = 5,
                          config: TurnConfig = TurnConfig()) -> dict[str, Any]:
    """Per-step cost of the turn: Python engine, native engine, C over the same .so,
    interleaved medians [us] (the native keys are None without the native master)."""
    config = TurnConfig(ki=config.ki, turn_time=config.turn_time, duration=config.duration,
                        forcing_frequency=config.forcing_frequency, step=config.step,
                        heading_after=config.heading_after, amplitude=amplitude)
    grid = turn_grid(config.duration, config.step, config.turn_time, config.period)
    steps = grid.size - 1
    with tempfile.TemporaryDirectory(prefix="sleigh-speed-") as tmp, \
            open_plant(fmu_path) as plant:
        folder = Path(tmp)
        binary = compile_reference_loop(C_SOURCE, folder)
        grid.astype("<f8").tofile(folder / "grid.bin")
        library = plant._binary_path()
        vr = plant.vr
        command = [str(binary), str(library), plant.model_description.guid,
                   str(folder / "grid.bin"), repr(amplitude), repr(config.ki),
                   repr(config.forcing_frequency), repr(config.turn_time),
                   repr(config.heading_after), "1", str(vr["tau"]), str(vr["theta"]),
                   str(vr["omega"])]
        python_us, native_us, master_us, c_us = [], [], [], []
        load_before = os.getloadavg()
        run = run_turn(config, plant=plant, engine="python")  # warm-up
        controller, master_seconds = _native_runner(plant, config, grid)
        native = None
        c_result: dict[str, Any] = {}
        try:
            if controller is not None:
                native = run_turn(config, plant=plant, engine="native", controller=controller)
            for _ in range(repeats):
                start = time.perf_counter()
                run = run_turn(config, plant=plant, engine="python")
                python_us.append((time.perf_counter() - start) / steps * 1e6)
                if controller is not None:
                    start = time.perf_counter()
                    native = run_turn(config, plant=plant, engine="native",
                                      controller=controller)
                    native_us.append((time.perf_counter() - start) / steps * 1e6)
                    master_us.append(master_seconds() / steps * 1e6)
                done = subprocess.run(command, capture_output=True, text=True)
                if done.returncode != 0:
                    raise HarnessError(f"the C turn loop failed: {done.stderr.strip()}")
                c_result = json.loads(done.stdout)
                c_us.append(float(c_result["median_us"]))
        finally:
            if controller is not None:
                controller.close()
    harness_median, c_median = statistics.median(python_us), statistics.median(c_us)
    native_median = statistics.median(native_us) if native_us else None
    master_median = statistics.median(master_us) if master_us else None
    return {"steps": steps, "harness_us": harness_median, "c_us": c_median,
            "ratio": harness_median / c_median, "target_ratio": TARGET_RATIO,
            "native_us": native_median, "native_master_us": master_median,
            "native_ratio": None if native_median is None else native_median / c_median,
            "native_master_ratio": None if master_median is None else master_median / c_median,
            "native_speedup": None if native_median is None else harness_median / native_median,
            "harness_samples_us": python_us, "native_samples_us": native_us,
            "native_master_samples_us": master_us, "c_samples_us": c_us,
            "theta_mean_difference_rad": abs(float(c_result["theta_mean_final"])
                                             - float(run.theta_mean[-1])),
            "native_theta_mean_difference_rad": None if native is None else float(
                max(abs(native.theta_mean - run.theta_mean))),
            "load_average_before": load_before, "load_average": os.getloadavg()}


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
    before = ", ".join(f"{v:.2f}" for v in closed_loop.get("load_average_before", ()))
    c = closed_loop
    native = [
        f"{'  closed loop per step, native engine':<44}{c['native_us']:9.2f} us "
        f"(run_turn: controller FMU + native master)",
        f"{'  closed loop per step, native master alone':<44}{c['native_master_us']:9.2f} us "
        "(the one C call)",
    ] if c.get("native_us") is not None else [
        f"{'  closed loop per step, native engine':<44}{'n/a':>9} (no native master built)"]
    ratios = [
        f"{'  ratio native engine / C (target <= 3)':<44}{c['native_ratio']:9.2f}"
        f"{'  met' if c['native_ratio'] <= TARGET_RATIO else '  NOT met'}",
        f"{'  ratio native master alone / C':<44}{c['native_master_ratio']:9.2f}",
        f"{'  speed-up native / python engine':<44}{c['native_speedup']:9.1f}",
        f"{'  max |theta_mean| native - python':<44}{c['native_theta_mean_difference_rad']:9.1e} rad",
    ] if c.get("native_us") is not None else []
    return [
        f"speed against C (issue 13), load average {load} (before: {before or 'n/a'})",
        f"{'  closed loop per step, python engine':<44}{c['harness_us']:9.2f} us "
        "(run_turn: Python controllers)",
        *native,
        f"{'  closed loop per step, C over the same .so':<44}{c['c_us']:9.2f} us "
        "(harness/bench/c/turn_loop.c)",
        f"{'  ratio python engine / C':<44}{c['ratio']:9.2f}",
        *ratios,
        f"{'  |theta_mean(end)| python - C':<44}{c['theta_mean_difference_rad']:9.1e} rad",
        f"{'  sleigh turn --json, whole process':<44}{startup['turn_json_s']:9.3f} s "
        f"(target {startup['turn_target_s']:g} s)",
        f"{'  sleigh --help, whole process':<44}{startup['help_s']:9.3f} s "
        f"(target {startup['help_target_s']:g} s)",
    ]
