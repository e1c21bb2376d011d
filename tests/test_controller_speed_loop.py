"""The controller FMU's speed loop (speed_gain, speed_start, target_vnet; inputs x, y; output
amplitude; docs/scenarios.md [forcing]) through fmpy, FMI 2.0 and 3.0, against the loop
written out here from its definition: once per period T, at the communication point on
t = kT, |A| += speed_gain (target_vnet - v), v the net speed since the last boundary (from
rest at the origin at t = 0), the sign of A kept, A >= 0 in magnitude; before speed_start a
boundary only measures."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract

from helpers.controller_host import VR, make_controller
from helpers.controller_host3 import Host3
from helpers.paths import CONTROLLER_FMU3_PATH

OMEGA, STEP, DURATION = 1.3, 0.05, 60.0
PERIOD = 2.0 * math.pi / OMEGA
LOOP = {"law": 0, "forcing_amplitude": -1.1403, "forcing_frequency": OMEGA, "speed_gain": 0.8,
        "target_vnet": 0.2, "speed_start": 15.0, "communication_step": STEP}


def _grid() -> np.ndarray:
    """Multiples of the step with every kT inserted (a multiple within 1e-3 h replaced)."""
    base = np.arange(0.0, DURATION + 0.5 * STEP, STEP)
    boundaries = PERIOD * np.arange(1, int(DURATION / PERIOD) + 1)
    keep = [t for t in base if np.min(np.abs(boundaries - t)) > 1e-3 * STEP]
    return np.unique(np.concatenate([keep, boundaries]))


def _position(t: float) -> tuple[float, float]:
    """A sleigh creeping at ~0.14 m/s with a wobble (not the plant: any x, y will do)."""
    return 0.12 * t + 0.3 * math.sin(0.7 * t), 0.07 * t - 0.2 * math.cos(0.4 * t) + 0.2


def _reference(grid: np.ndarray, parameters: dict) -> np.ndarray:
    """A at every point of grid, from the definition (boundary k at k T)."""
    amplitude, sign = parameters["forcing_amplitude"], math.copysign(1.0, parameters["forcing_amplitude"])
    last, k, out = (0.0, 0.0, 0.0), 1, []
    for t in grid:
        if abs(t - k * PERIOD) <= 1e-9 * t:
            x, y = _position(t)
            v = math.dist((x, y), last[1:]) / (t - last[0])
            if t >= parameters["speed_start"]:
                magnitude = abs(amplitude) + parameters["speed_gain"] * (parameters["target_vnet"] - v)
                amplitude = sign * max(0.0, magnitude)
            last, k = (t, x, y), k + 1
        out.append(amplitude)
    return np.array(out)


class _Fmi2:
    def __init__(self, parameters):
        self.host = make_controller(parameters)

    def sample(self, t, x, y):
        self.host.fmu.setReal([VR["x"], VR["y"]], [x, y])
        return self.host.get("amplitude", "feedforward_torque", "tau")

    def step(self, t, h):
        self.host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def free(self):
        self.host.free()


class _Fmi3:
    def __init__(self, parameters, unzipped):
        self.host = Host3(unzipped, parameters)

    def sample(self, t, x, y):
        self.host.fmu.setFloat64([VR["x"], VR["y"]], [x, y])
        return self.host.fmu.getFloat64([VR["amplitude"], VR["feedforward_torque"], VR["tau"]])

    def step(self, t, h):
        self.host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def free(self):
        self.host.fmu.terminate()
        self.host.fmu.freeInstance()


def _run(instance, grid) -> np.ndarray:
    out = []
    try:
        for t, t_next in zip(grid, list(grid[1:]) + [None]):
            out.append(instance.sample(t, *_position(t)))
            if t_next is not None:
                instance.step(t, t_next - t)
    finally:
        instance.free()
    return np.array(out)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_the_amplitude_is_the_definitions(version, tmp_path):
    grid = _grid()
    instance = (_Fmi2(LOOP) if version == "fmi2"
                else _Fmi3(LOOP, extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path))))
    got = _run(instance, grid)
    expected = _reference(grid, LOOP)
    assert np.allclose(got[:, 0], expected, rtol=1e-12, atol=0.0)
    # It acted: constant before speed_start, then corrected at every boundary (v < target).
    changes = np.flatnonzero(np.diff(got[:, 0]))
    assert len(changes) == int(DURATION / PERIOD) - int(LOOP["speed_start"] / PERIOD)
    assert grid[changes[0] + 1] >= LOOP["speed_start"]
    assert abs(got[-1, 0]) != abs(LOOP["forcing_amplitude"])
    # The feedforward and tau (law 0) are A sin(Omega t) with the A in force.
    assert np.allclose(got[:, 1], got[:, 0] * np.sin(OMEGA * grid), rtol=1e-15, atol=1e-15)
    assert np.array_equal(got[:, 2], got[:, 1])


def test_the_amplitude_never_changes_sign():
    """A target far above the speed: |A| grows; far below: |A| reaches 0, never past it."""
    grid = _grid()
    for vnet, grows in ((5.0, True), (1e-3, False)):
        parameters = {**LOOP, "target_vnet": vnet, "speed_gain": 3.0, "speed_start": 0.0}
        got = _run(_Fmi2(parameters), grid)[:, 0]
        assert np.all(got <= 0.0) and np.allclose(got, _reference(grid, parameters), rtol=1e-12)
        assert (abs(got[-1]) > 1.1403) == grows
        if not grows:
            assert got[-1] == 0.0


def test_without_gain_nothing_changes():
    grid = _grid()
    got = _run(_Fmi2({**LOOP, "speed_gain": 0.0}), grid)
    assert np.all(got[:, 0] == LOOP["forcing_amplitude"])


def test_a_restored_state_replays_the_loop():
    grid = _grid()
    instance = _Fmi2(LOOP)
    fmu = instance.host.fmu
    first_part = []
    try:
        middle = int(0.5 * len(grid))
        for t, t_next in zip(grid[:middle], grid[1:middle + 1]):
            first_part.append(instance.sample(t, *_position(t)))
            instance.step(t, t_next - t)
        blob = fmu.serializeFMUstate(fmu.getFMUstate())
        runs = []
        for _ in range(2):
            restored = fmu.deSerializeFMUstate(blob)
            fmu.setFMUstate(restored)
            fmu.freeFMUstate(restored)
            rest = []
            for t, t_next in zip(grid[middle:], list(grid[middle + 1:]) + [None]):
                rest.append(instance.sample(t, *_position(t)))
                if t_next is not None:
                    instance.step(t, t_next - t)
            runs.append(np.array(rest))
    finally:
        instance.free()
    assert runs[0].tobytes() == runs[1].tobytes()
    assert np.allclose(runs[0][:, 0], _reference(grid, LOOP)[middle:], rtol=1e-12)
