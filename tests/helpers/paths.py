"""Paths the tests use: the repository and the FMUs under test.

SLEIGH_FMU / SLEIGH_FMU3 point the tests at other builds (./build.sh sanitize)."""
from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FMU_PATH = Path(os.environ.get("SLEIGH_FMU", ROOT / "dist" / "ChaplyginSleigh.fmu"))
FMU3_PATH = Path(os.environ.get("SLEIGH_FMU3", ROOT / "dist" / "ChaplyginSleigh-fmi3.fmu"))
# The controller FMUs and the turn's SSP archive (issue 12); SLEIGH_CTRL_FMU /
# SLEIGH_CTRL_FMU3 point at other builds.
CONTROLLER_FMU_PATH = Path(os.environ.get("SLEIGH_CTRL_FMU", ROOT / "dist" / "SleighController.fmu"))
CONTROLLER_FMU3_PATH = Path(os.environ.get("SLEIGH_CTRL_FMU3",
                                           ROOT / "dist" / "SleighController-fmi3.fmu"))
SSP_PATH = ROOT / "dist" / "SleighTurn.ssp"
SSP_SCHEMA_DIR = ROOT.parent / "shared" / "ssp-schema"
# The FMUs' C by role, every folder on the include path as build.sh's FMU_INCLUDES: what both
# FMUs share (host layer, glue headers, glibc shim), the plant's and the controller's.
C_COMMON = ROOT / "fmu" / "src" / "common"
C_PLANT = ROOT / "fmu" / "src" / "plant"
C_CONTROLLER = ROOT / "fmu" / "src" / "controller"
C_INCLUDES = [f"-I{folder}" for folder in (C_COMMON, C_PLANT, C_CONTROLLER)]
