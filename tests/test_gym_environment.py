"""harness.SleighEnv, the Gymnasium environment of the plant FMU: Gymnasium's own checker
in both action modes, seeded resets, a step against the independent scipy DOP853 model
(tests/helpers/reference_model.py), the reward's maximum on target, bad input, close()."""
from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from scipy.integrate import simpson

import harness
from harness.environment import OBSERVATION_NAMES, heading_speed_reward
from helpers.paths import ROOT
from helpers.reference_model import reference

START = [0.3, 0.1, 0.2, 0.0, 0.0, 0.0, 0.0]  # u, omega, theta, x, y, phi, phi_dot
COLUMN = {name: i for i, name in enumerate(OBSERVATION_NAMES)}


@pytest.fixture
def make_env():
    made = []

    def make(*args, **kwargs):
        env = harness.SleighEnv(*args, **kwargs)
        made.append(env)
        return env

    yield make
    for env in made:
        env.close()


@pytest.mark.parametrize("mode", ["torque", "forcing"])
def test_gymnasium_env_checker_passes(make_env, mode):
    env = make_env(mode)
    with warnings.catch_warnings():
        # Gymnasium advises normalised Box bounds; the bounds here are physical (N m, m).
        warnings.simplefilter("ignore", UserWarning)
        check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (len(OBSERVATION_NAMES),)
    assert env.action_space.shape == ((1,) if mode == "torque" else (2,))


@pytest.mark.parametrize("mode", ["torque", "forcing"])
def test_a_seeded_reset_is_reproducible(make_env, mode):
    env = make_env(mode)
    actions = [env.action_space.sample() for _ in range(5)]

    def episode(seed):
        first, _ = env.reset(seed=seed)
        return [first] + [env.step(a)[0] for a in actions]

    one, again, other = episode(7), episode(7), episode(8)
    np.testing.assert_array_equal(np.array(one), np.array(again))
    assert one[0][COLUMN["theta"]] != other[0][COLUMN["theta"]]
    assert abs(one[0][COLUMN["theta"]]) <= math.pi / 4  # the default spread


def test_a_torque_step_matches_the_reference_model(make_env):
    """A constant torque over 40 communication steps: the FMU's outputs agree with scipy
    DOP853 (rtol 1e-10) of the paper's (4)-(8) at every step to 1e-8 (the FMU's own
    integrator runs at rel 1e-10, abs 1e-12)."""
    env = make_env("torque")
    observation, _ = env.reset(options={"initial_state": START})
    rows = [observation]
    for _ in range(40):
        rows.append(env.step(np.array([1.5], dtype=np.float32))[0])
    rows = np.array(rows)
    times = np.arange(41) * env.communication_step
    expected = reference(times, lambda t: 1.5, START, rtol=1e-10, atol=1e-12)
    for name, column in (("u", 0), ("omega", 1), ("theta", 2), ("x", 3), ("y", 4),
                         ("phi_dot", 6)):
        np.testing.assert_allclose(rows[:, COLUMN[name]], expected[:, column], rtol=0,
                                   atol=1e-8, err_msg=name)


def test_a_forcing_period_matches_the_reference_model(make_env):
    """Two periods of (A, T_I) = (2, 0.3): tau = 2 sin t + 0.3 in the reference model.
    The state agrees to 1e-6 (the quadratic through t, t+h/2, t+h of the sinusoid, O(h^3)
    per step) and the window's mean heading and net speed (12) to 1e-7 (the Hermite
    interpolant of theta, O(h^4))."""
    env = make_env("forcing")
    env.reset(options={"initial_state": START})
    env.step([2.0, 0.3])
    observation, _, terminated, truncated, info = env.step([2.0, 0.3])
    period = 2 * math.pi
    assert info["time"] == pytest.approx(2 * period, rel=1e-12)
    times = np.linspace(0.0, 2 * period, 4001)
    expected = reference(times, lambda t: 2.0 * math.sin(t) + 0.3, START, rtol=1e-10,
                         atol=1e-12)
    np.testing.assert_allclose(observation[:5], expected[-1, :5], rtol=0, atol=1e-6)
    second = expected[2000:]
    mean_heading = simpson(second[:, 2], x=times[2000:]) / period
    net_speed = math.hypot(second[-1, 3] - second[0, 3], second[-1, 4] - second[0, 4]) / period
    assert observation[COLUMN["theta_mean"]] == pytest.approx(mean_heading, abs=1e-7)
    assert observation[COLUMN["net_speed"]] == pytest.approx(net_speed, abs=1e-7)
    assert info["mean_square_torque"] == pytest.approx(0.5 * 2.0**2 + 0.3**2)
    assert not terminated and not truncated


def test_the_reward_is_largest_with_the_target_reached(make_env):
    """Run three periods of the feedforward A = -1.1403 (no effort cost); an episode whose
    targets are the reached mean heading and net speed gets reward 0, the maximum; any other
    target gets less."""
    def third_reward(**targets):
        env = make_env("forcing", effort_weight=0.0)
        observation, _ = env.reset(options={"initial_state": START, **targets})
        for _ in range(3):
            observation, reward, *_ = env.step([-1.1403, 0.0])
        return observation, reward

    reached, _ = third_reward()
    heading, speed = reached[COLUMN["theta_mean"]], reached[COLUMN["net_speed"]]
    _, on_target = third_reward(target_heading=heading, target_speed=speed)
    assert on_target == 0.0
    for targets in ({"target_heading": heading + 0.1}, {"target_heading": heading - 0.1},
                    {"target_speed": speed + 0.05}, {"target_speed": max(0.0, speed - 0.05)},
                    {"target_heading": heading + 2 * math.pi - 0.01}):
        assert third_reward(target_heading=targets.get("target_heading", heading),
                            target_speed=targets.get("target_speed", speed))[1] < on_target
    # the heading error is wrapped: a full turn away is on target
    assert heading_speed_reward(2 * math.pi, 0.2, 0.2, 0.0, 1.0, 10.0, 0.01) == pytest.approx(0.0)
    assert heading_speed_reward(0.0, 0.2, 0.2, 1.0, 1.0, 10.0, 0.01) == pytest.approx(-0.01)


def test_truncation_at_the_maximum_duration(make_env):
    env = make_env("torque", max_duration=0.5)
    env.reset(seed=0)
    flags = [env.step([0.0])[3] for _ in range(10)]
    assert flags == [False] * 9 + [True]


def test_close_frees_the_plant(make_env):
    env = make_env("torque")
    env.reset(seed=0)
    env.close()
    env.close()  # idempotent
    with pytest.raises(harness.PlantError, match="closed"):
        env.step([0.0])


@pytest.mark.parametrize("kwargs, message", [
    ({"action_mode": "angle"}, "action_mode must be one of torque, forcing, got 'angle'"),
    ({"torque_limit": -1.0}, "torque_limit must be finite and > 0, got -1.0"),
    ({"target_speed": math.nan}, "target_speed must be finite and >= 0, got nan"),
])
def test_bad_arguments_are_named(kwargs, message):
    with pytest.raises(harness.InputError) as caught:
        harness.SleighEnv(**kwargs)
    assert message in str(caught.value)


def test_bad_actions_and_options_are_named(make_env):
    env = make_env("forcing")
    env.reset(seed=0)
    with pytest.raises(harness.InputError, match="action must be 2 finite number"):
        env.step([1.0])
    with pytest.raises(harness.InputError, match="unknown option.*'heading'"):
        env.reset(options={"heading": 1.0})


def test_the_environment_is_exported_lazily():
    """``harness.SleighEnv`` is in ``__all__`` and importing ``harness`` does not import
    gymnasium (the lazy export keeps ``sleigh --help`` fast)."""
    assert "SleighEnv" in harness.__all__
    code = "import sys, harness; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == "False"


def test_gymnasium_make_builds_it_from_its_id():
    """``gymnasium.make`` with the module-qualified id imports and builds it in a fresh
    interpreter (keyword arguments passed through)."""
    code = ("import gymnasium\n"
            "env = gymnasium.make('harness.environment:harness/Sleigh-v0', action_mode='forcing')\n"
            "observation, _ = env.reset(seed=3)\n"
            "print(type(env.unwrapped).__name__, env.unwrapped.action_mode, observation.shape)\n"
            "env.close()\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout
    assert out.split() == ["SleighEnv", "forcing", "(9,)"]
