"""The plant FMU keeps the integrator's first-same-as-last stage between doSteps
(fmu/src/plant/dopri54.c ``dopri54_integrate_fsal``, fmu/src/plant/sleigh_instance.c
``sleigh_step_cached``): a doStep that starts from bit for bit the time, state, input and
parameters the last one ended at uses f from there instead of evaluating it again (one
right-hand-side evaluation less per doStep: 256 of the ~1800 of a sampled period).

f is a pure function of those, so the numbers must be those of evaluating it afresh: each
doStep is checked against the same doStep taken after the cache was emptied (an FMU state
saved, another doStep taken, the state restored: the time and state then differ from the
cache's, so f is evaluated again), while the input ``tau`` changes between doSteps (the
cache must not serve a stale f) or stays (the cache serves it), in FMI 2.0 and 3.0."""
from __future__ import annotations

import math

import numpy as np
import pytest

from harness.fmu.plant import ForcingSpec, open_plant
from helpers.paths import FMU3_PATH, FMU_PATH
from helpers.shooting import _flow

STEPS = 24


def _walk(path, torques, fresh: bool) -> list[np.ndarray]:
    """The states after each of STEPS doSteps of T/STEPS under ``tau = torques[k]``; with
    ``fresh`` the integrator's cached stage is emptied before every doStep."""
    forcing = ForcingSpec(amplitude=6.0, frequency=2.0, phase=0.0)
    dt = (2.0 * math.pi / forcing.frequency) / STEPS
    states = []
    with open_plant(path) as plant:
        plant.reset(initial_state=(0.7, -0.3), forcing=forcing, start_time=0.0)
        for torque in torques:
            if fresh:
                saved = plant.save()
                plant.step(dt, torque + 1.0)  # moves the cache to another time and state
                plant.restore(saved)
                plant.discard(saved)
            plant.step(dt, torque)
            states.append(plant.state().copy())
    return states


@pytest.mark.parametrize("path", [FMU_PATH, FMU3_PATH], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("changing", [False, True], ids=["held-input", "changing-input"])
def test_a_cached_first_stage_gives_the_bits_of_a_fresh_one(path, changing):
    torques = [0.25 * (k % 3) if changing else 0.25 for k in range(STEPS)]
    cached = _walk(path, torques, fresh=False)
    fresh = _walk(path, torques, fresh=True)
    for k, (a, b) in enumerate(zip(cached, fresh)):
        assert np.array_equal(a, b), (k, a - b)
    assert np.all(np.isfinite(cached[-1])) and not np.array_equal(cached[0], cached[-1])


def test_a_sampled_period_matches_scipy():
    """256 doSteps of T/256 (the cached stage used 255 times) against an independent scipy
    DOP853 integration (rtol 1e-12) of the same period: within the FMU's tolerances."""
    forcing = ForcingSpec(amplitude=12.0, frequency=1.0, phase=0.0)
    period = 2.0 * math.pi
    times = np.arange(257) * (period / 256)
    with open_plant(FMU_PATH) as plant:
        plant.reset(initial_state=(1.0, 0.5), forcing=forcing, start_time=0.0)
        samples = plant.sample(times, outputs=False)
    reference = _flow([1.0, 0.5, 0.0, 0.0, 0.0], 12.0, 1.0, period, t_eval=times).y.T
    assert samples[:, :5] == pytest.approx(reference, rel=1e-7, abs=1e-8)
