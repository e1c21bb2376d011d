"""Instance pointers that are not live instances, in both FMUs (the plant and
the controller) and both FMI versions: a freed instance, freed again, and a
wild pointer (a copy of a live instance's first bytes in a ctypes buffer).
Each call returns fmi2Error/fmi3Error (3), logs nothing (there is no
instance to log through) and writes nothing; the process lives and the live
instance still steps.  Before the registry of live instances
(fmu/src/common/sleigh_host.c) the child died: SIGSEGV or glibc's double-free
abort.

Each checked call prints "ROBUSTNESS | case | status | category | message"
(docs/make_robustness.py makes docs/robustness.md from these lines)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from helpers.controller_host import unzipped as unzipped_controller
from helpers.paths import CONTROLLER_FMU3_PATH, CONTROLLER_FMU_PATH

TESTS = Path(__file__).resolve().parent
ERROR = 3


def _probe(directory: str, version: str) -> tuple[list[dict], dict]:
    run = subprocess.run([sys.executable, "-m", "helpers.instance_probe", directory, version],
                         cwd=TESTS, capture_output=True, text=True, timeout=60,
                         env=os.environ.copy())
    assert run.returncode == 0, (run.returncode, run.stdout[-2000:], run.stderr[-2000:])
    lines = [json.loads(line) for line in run.stdout.splitlines() if line.startswith("{")]
    return lines[:-1], lines[-1]


@pytest.mark.parametrize("fmu", ["plant", "controller"])
@pytest.mark.parametrize("version", ["2", "3"])
def test_freed_and_wild_instances_are_refused(fmu, version, unzipped, unzipped3):
    if fmu == "plant":
        directory = unzipped if version == "2" else unzipped3
    else:
        directory = unzipped_controller(CONTROLLER_FMU_PATH if version == "2" else CONTROLLER_FMU3_PATH)
    calls, usable = _probe(directory, version)
    functions = {c["function"] for c in calls if c["status"] is not None}
    assert len(functions) == 7, functions
    assert {c["case"] for c in calls} == {"freed", "freed twice", "wild"}
    prefix = "SleighController " if fmu == "controller" else ""
    for c in calls:
        assert c["messages"] == [], c
        if c["status"] is None:  # fmiNFreeInstance returns nothing: it returned
            continue
        assert c["status"] == ERROR, c
        print(f"ROBUSTNESS | {prefix}{c['function']} on a {c['case']} instance | {ERROR} | (none) | "
              "(nothing logged: not a live instance, no logger to use)")
    assert usable == {"usable": [0, 0, 0], "messages": []}
