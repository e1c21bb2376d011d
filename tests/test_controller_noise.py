"""The controller FMU's torque noise (torque_noise, seed; docs/scenarios.md [disturbance]):
through fmpy (FMI 2.0 and 3.0) the draw at every communication point is bit for bit
torque_noise times the independent Python splitmix64 + Box-Muller of tests/helpers/, the
generator matches splitmix64's published test vector, the draws have the normal's mean and
spread, and an FMU state taken mid-run replays the same draws."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract

from helpers.controller_host import VR, make_controller
from helpers.controller_host3 import Host3
from helpers.noise_reference import normal_draws, splitmix64_stream
from helpers.paths import CONTROLLER_FMU3_PATH

STD, SEED, STEP = 0.3, 7, 0.05
NOISE = {"law": 0, "forcing_amplitude": 0.0, "torque_noise": STD, "seed": SEED,
         "communication_step": STEP}


def test_the_reference_is_splitmix64():
    """The published first outputs of splitmix64 from seed 1234567 (the test vector of
    Vigna's splitmix64.c and of java.util.SplittableRandom's algorithm)."""
    assert splitmix64_stream(1234567, 5) == [6457827717110365317, 3203168211198807973,
                                             9817491932198370423, 4593380528125082431,
                                             16408922859458223821]


def _run2(host, steps: int, start: int = 0) -> np.ndarray:
    out = []
    for k in range(start, steps):
        out.append(host.get("tau", "noise_torque"))
        host.fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
    return np.array(out)


def test_fmi2_draws_are_the_reference_bit_for_bit():
    host = make_controller(NOISE)
    try:
        got = _run2(host, 500)
    finally:
        host.free()
    expected = np.array([STD * z for z in normal_draws(SEED, 500)])
    assert got[:, 1].tobytes() == expected.tobytes()      # noise_torque
    assert got[:, 0].tobytes() == expected.tobytes()      # tau = 0 + 0 + noise (law 0, A = 0)


def test_fmi3_draws_are_the_reference_bit_for_bit(tmp_path):
    unzipped = extract(str(CONTROLLER_FMU3_PATH), unzipdir=str(tmp_path))
    host = Host3(unzipped, NOISE)
    out = []
    try:
        for k in range(300):
            out.append(host.fmu.getFloat64([VR["tau"], VR["noise_torque"]]))
            host.fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
    finally:
        host.fmu.terminate()
        host.fmu.freeInstance()
    expected = np.array([STD * z for z in normal_draws(SEED, 300)])
    got = np.array(out)
    assert got[:, 0].tobytes() == got[:, 1].tobytes() == expected.tobytes()


def test_the_noise_adds_to_the_law_and_the_feedforward():
    """With the paper's integral law and A: tau - feedforward_torque - heading_torque is the
    draw (to rounding of the sum), and noise_torque is the draw exactly."""
    host = make_controller({**NOISE, "law": 1, "forcing_amplitude": -1.1403, "ki": 0.003,
                            "turn_time": 2.0})
    draws = normal_draws(SEED, 200)
    try:
        for k in range(200):
            theta, omega = 0.1 * math.sin(0.3 * k * STEP), 0.03 * math.cos(0.3 * k * STEP)
            host.fmu.setReal([VR["theta"], VR["omega"]], [theta, omega])
            tau, ff, heading, noise = host.get("tau", "feedforward_torque", "heading_torque",
                                               "noise_torque")
            assert noise == STD * draws[k]
            assert tau == (ff + heading) + noise
            host.fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
    finally:
        host.free()


def test_draws_have_the_normal_mean_and_spread():
    """4000 draws through the FMU: mean within 5 standard errors of 0, standard deviation
    within 5 of its standard errors (1/sqrt(2n)) of torque_noise; seeds 0 and 1 differ."""
    n = 4000
    for seed in (0, 1):
        host = make_controller({**NOISE, "seed": seed})
        try:
            z = _run2(host, n)[:, 1] / STD
        finally:
            host.free()
        assert abs(z.mean()) < 5.0 / math.sqrt(n)
        assert abs(z.std() - 1.0) < 5.0 / math.sqrt(2 * n)
        assert abs(z).max() < 6.0
        if seed == 0:
            first = z
    assert not np.array_equal(first, z)


def test_a_restored_state_replays_the_draws():
    host = make_controller(NOISE)
    try:
        _run2(host, 50)
        state = host.fmu.getFMUstate()
        blob = host.fmu.serializeFMUstate(state)
        first = _run2(host, 120, 50)
        host.fmu.setFMUstate(state)
        again = _run2(host, 120, 50)
        restored = host.fmu.deSerializeFMUstate(blob)
        host.fmu.setFMUstate(restored)
        third = _run2(host, 120, 50)
        host.fmu.freeFMUstate(state)
        host.fmu.freeFMUstate(restored)
    finally:
        host.free()
    expected = np.array([STD * z for z in normal_draws(SEED, 120)[50:]])
    assert first[:, 1].tobytes() == again[:, 1].tobytes() == third[:, 1].tobytes() \
        == expected.tobytes()


@pytest.mark.parametrize("seed", [-1, -2**31])
def test_a_negative_seed_is_refused(seed):
    from helpers.controller_host import ERROR, status_of

    host = make_controller(initialize=False)
    try:
        host.fmu.setupExperiment(startTime=0.0)
        host.fmu.enterInitializationMode()
        assert status_of(lambda: host.fmu.setInteger([VR["seed"]], [seed])) == ERROR
        assert host.log[-1].message.endswith(f"seed must be an integer >= 0, got {seed}")
    finally:
        host.free()
