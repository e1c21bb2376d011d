"""Helpers of the native master's tests (tests/test_native.py): the turn on both engines
over the FMUs under test, and `sleigh` as a whole process."""
from __future__ import annotations

import os
import subprocess
import sys

from harness.fmu.plant import open_plant
from harness.native.master import ControllerFmu
from harness.simulation.turn import TurnConfig, TurnResult, run_turn

from .paths import CONTROLLER_FMU_PATH, FMU_PATH, ROOT


def both_engines(config: TurnConfig = TurnConfig()) -> tuple[TurnResult, TurnResult]:
    """(python, native) runs of ``config`` on one plant instance of the FMU under test, the
    native one with the controller FMU under test."""
    with open_plant(FMU_PATH) as plant, ControllerFmu(CONTROLLER_FMU_PATH) as controller:
        python = run_turn(config, plant=plant, engine="python")
        native = run_turn(config, plant=plant, engine="native", controller=controller)
    return python, native


def sleigh(*args: str, **env: str) -> subprocess.CompletedProcess:
    """``python -m harness ARGS`` in the repository, ``env`` added to the environment."""
    environment = dict(os.environ)
    environment.update(env)
    return subprocess.run([sys.executable, "-m", "harness", *args], cwd=ROOT,
                          capture_output=True, text=True, env=environment)
