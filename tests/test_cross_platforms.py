"""After ./build.sh cross (which runs each binary under wine / qemu-user against linux64, to
1e-12: the plant's open loop and the turn of plant and controller), every FMU ships every
platform: the plant and the controller, FMI 2.0 (linux64, win64, aarch64-linux) and FMI 3.0
(x86_64-linux, x86_64-windows, aarch64-linux), in dist/, in the harness's package data and
inside the SSP archive, so the turn runs on Windows and ARM.  Before: the controller FMUs
held linux64 / x86_64-linux only.  Skipped until the cross stage has run (.ci/run runs it
after the test suite)."""
from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest

from helpers.paths import ROOT, SSP_PATH

PLATFORMS = {"ChaplyginSleigh.fmu": {"linux64", "win64", "aarch64-linux"},
             "SleighController.fmu": {"linux64", "win64", "aarch64-linux"},
             "ChaplyginSleigh-fmi3.fmu": {"x86_64-linux", "x86_64-windows", "aarch64-linux"},
             "SleighController-fmi3.fmu": {"x86_64-linux", "x86_64-windows", "aarch64-linux"}}
CROSS = ROOT / "build" / "cross"
RUNS = ["win64-turn2", "win64-turn3", "aarch64-turn2", "aarch64-turn3"]

pytestmark = pytest.mark.skipif(not all((CROSS / f"{r}.txt").is_file() for r in RUNS),
                                reason="./build.sh cross has not run")


def _platforms(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as fmu:
        return {n.split("/")[1]: fmu.read(n) for n in fmu.namelist()
                if n.startswith("binaries/") and not n.endswith("/")}


def _fmus():
    found = [(f"dist/{name}", (ROOT / "dist" / name).read_bytes()) for name in PLATFORMS]
    found += [(f"harness/data/{name}", (ROOT / "harness" / "data" / name).read_bytes())
              for name in PLATFORMS if (ROOT / "harness" / "data" / name).is_file()]
    with zipfile.ZipFile(SSP_PATH) as ssp:
        found += [(f"{SSP_PATH.name}!{n}", ssp.read(n)) for n in ssp.namelist() if n.endswith(".fmu")]
    return found


@pytest.mark.parametrize("label, data", _fmus(), ids=[f[0] for f in _fmus()])
def test_every_fmu_ships_every_platform(label, data):
    name = label.rsplit("/", 1)[-1]
    assert set(_platforms(data)) == PLATFORMS[name], label


def test_the_ssp_holds_the_dist_fmus():
    with zipfile.ZipFile(SSP_PATH) as ssp:
        for name in ("ChaplyginSleigh.fmu", "SleighController.fmu"):
            assert _platforms(ssp.read(f"resources/{name}")) == _platforms(
                (ROOT / "dist" / name).read_bytes())


@pytest.mark.parametrize("run", RUNS)
def test_the_turn_on_each_platform_is_the_linux64_turn(run):
    """The closed loop, the controller included, under wine / qemu-user (1001 points:
    t, the plant's seven states, tau, theta_mean, heading_torque, theta_reference)."""
    other = np.loadtxt(CROSS / f"{run}.txt")
    linux = np.loadtxt(CROSS / f"linux64-turn{run[-1]}.txt")
    assert other.shape == linux.shape == (1001, 12)
    assert np.max(np.abs(other - linux)) <= 1e-12
    assert np.ptp(linux[:, 3]) > 1.0  # the heading turned
