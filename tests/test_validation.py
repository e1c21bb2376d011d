"""The shared input checks (harness.validation) as every module uses them, the Plant's
sampling and error messages, and the CLI's one-line errors for numerical failures,
unwritable folders and non-finite results."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from harness import validation
from harness.cli import main
from harness.analysis.feedforward import solve_feedforward
from harness.analysis.harmonic_balance import solve_harmonic_balance
from harness.analysis.limit_cycle import find_limit_cycle
from harness.errors import (FeedforwardError, HarmonicBalanceError, LimitCycleError, PlantError,
                            ScenarioError, SweepError)
from harness.fmu import ForcingSpec, open_plant
from harness.parameters import SleighParameters
from harness.simulation import TurnConfig, simulate_open_loop
from harness.sweeps import SweepGrid, closed_path_amplitudes, read_rows
from helpers.reference_model import reference, sine


class Bad(ValueError):
    pass


# -- the helpers ------------------------------------------------------------------------------

@pytest.mark.parametrize("value", [True, False, "2", b"2", None, [1.0], math.nan, math.inf,
                                   -math.inf, np.float64("nan")])
def test_finite_refuses_and_names_the_value(value):
    with pytest.raises(Bad) as info:
        validation.finite(value, "amplitude", Bad)
    assert str(info.value) == f"amplitude must be a finite number, got {value!r}"


def test_finite_accepts_real_numbers_of_any_type():
    assert validation.finite(2, "a", Bad) == 2.0
    assert validation.finite(np.float32(0.5), "a", Bad) == 0.5
    assert validation.finite(np.array(-1.25), "a", Bad) == -1.25
    assert type(validation.finite(np.int64(3), "a", Bad)) is float


def test_positive_non_negative_and_integer_bounds():
    assert validation.positive(1e-300, "w", Bad) == 1e-300
    with pytest.raises(Bad, match=r"^w must be > 0 rad/s, got 0\.0$"):
        validation.positive(0.0, "w", Bad, " rad/s")
    assert validation.non_negative(0.0, "ki", Bad) == 0.0
    with pytest.raises(Bad, match=r"^ki must be >= 0, got -1e-12$"):
        validation.non_negative(-1e-12, "ki", Bad)
    assert validation.integer(np.int32(3), "k", Bad) == 3
    for value in (0, 1.0, 2.5, True, "3", None):
        with pytest.raises(Bad, match=r"^k must be an integer >= 1, got "):
            validation.integer(value, "k", Bad)
    assert validation.integer(0, "settle", Bad, minimum=0) == 0


def test_json_helpers():
    assert validation.finite_json({"a": [1.0, math.nan, (math.inf, 2)], "b": None, "c": "x"}) == \
        {"a": [1.0, None, [None, 2]], "b": None, "c": "x"}
    text = json.dumps({"x": np.arange(2.0), "y": np.float32(0.5), "z": 1j, "p": Path("/a")},
                      default=validation.json_default)
    assert json.loads(text) == {"x": [0.0, 1.0], "y": 0.5, "z": [0.0, 1.0], "p": "/a"}
    with pytest.raises(TypeError, match="cannot write object"):
        json.dumps(object(), default=validation.json_default)


# -- every module refuses the same bad values, with its own error class -----------------------

CALLS = {
    "hb": (lambda v: solve_harmonic_balance(v, 1.0), HarmonicBalanceError),
    "hb omega": (lambda v: solve_harmonic_balance(2.0, v), HarmonicBalanceError),
    "feedforward": (lambda v: solve_feedforward(v, 1.0), FeedforwardError),
    "limit cycle": (lambda v: find_limit_cycle(v, 1.0), LimitCycleError),
    "limit cycle omega": (lambda v: find_limit_cycle(2.0, v), LimitCycleError),
    "open loop": (lambda v: simulate_open_loop(v, 1.0, 1.0, 0.1), ScenarioError),
    "turn": (lambda v: TurnConfig(ki=v), ScenarioError),
    "sweep grid": (lambda v: SweepGrid((v,), (1.0,)), SweepError),
    "closed paths": (lambda v: closed_path_amplitudes(v, 20.0), SweepError),
}


@pytest.mark.parametrize("call", list(CALLS))
@pytest.mark.parametrize("value", [True, "2", math.nan, -math.inf])
def test_each_module_names_the_bad_value(call, value):
    function, error = CALLS[call]
    with pytest.raises(error) as info:
        function(value)
    assert repr(value) in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("call, error", [
    (lambda: solve_harmonic_balance(1e308, 1.0), HarmonicBalanceError),
    (lambda: solve_harmonic_balance(1.0, 1e300), HarmonicBalanceError),
    (lambda: solve_feedforward(1e300, 1.0), FeedforwardError),
])
def test_overflow_is_a_solver_error_not_a_traceback(call, error):
    with pytest.raises(error, match="failed numerically"):
        call()


# -- the Plant --------------------------------------------------------------------------------

def test_plant_sample_is_the_step_by_step_loop_and_matches_the_reference(fmu_path):
    times = np.linspace(0.0, 10.0, 41)
    with open_plant(fmu_path) as plant:
        plant.reset(forcing=ForcingSpec(amplitude=2.0))
        sampled = plant.sample(times)
        plant.reset(forcing=ForcingSpec(amplitude=2.0))
        states = plant.sample(times, outputs=False)
        plant.reset(forcing=ForcingSpec(amplitude=2.0))
        by_hand = [plant.outputs()]
        for t in times[1:]:
            plant.advance(t - plant.time)
            by_hand.append(plant.outputs())
        assert plant.time == pytest.approx(10.0, abs=1e-12)
    assert sampled.shape == (41, 9) and states.shape == (41, 7)
    assert np.array_equal(sampled, np.array(by_hand))
    assert np.array_equal(states, sampled[:, :7])
    assert np.max(np.abs(states - reference(times, sine(2.0, 1.0)))) < 1e-7


def test_plant_save_restore_continues_bit_identically(fmu_path):
    with open_plant(fmu_path) as plant:
        plant.reset(forcing=ForcingSpec(amplitude=2.0))
        plant.advance(1.5)
        saved = plant.save()
        first = plant.sample([plant.time, 2.0, 3.0])
        plant.restore(saved)
        assert plant.time == 1.5
        second = plant.sample([plant.time, 2.0, 3.0])
        plant.discard(saved)
    assert np.array_equal(first, second) and not np.array_equal(first[0], first[-1])


def test_plant_directional_derivative_matches_the_equations(fmu_path):
    """d der(omega) / d tau = 1 / alpha (paper (7)); the default alpha is 2.5."""
    with open_plant(fmu_path) as plant:
        plant.reset(initial_state=(0.3, -0.2))
        (value,) = plant.directional_derivatives(["der(omega)"], ["tau"], [1.0])
    assert value == pytest.approx(1.0 / SleighParameters().alpha, rel=1e-15)


def test_plant_errors_carry_the_fmus_own_message(fmu_path, capfd):
    """A parameter set the FMU refuses (I_r = 0; SleighParameters refuses it too, so a plain
    object with the same attributes carries it past the Python check): the FMU's message,
    one line, nothing on stdout (fmpy's default logger would print it there)."""
    from dataclasses import asdict
    from types import SimpleNamespace

    refused = SimpleNamespace(**{**asdict(SleighParameters()), "rotor_inertia": 0.0})
    with open_plant(fmu_path, parameters=refused) as plant:
        with pytest.raises(PlantError) as info:
            plant.reset()
        assert "I_r" in str(info.value) and "\n" not in str(info.value)
        plant.params = SleighParameters()
        plant.reset()  # the instance is still usable
        plant.advance(0.1)
    with open_plant(fmu_path) as plant:
        plant.reset()
        with pytest.raises(PlantError) as info:
            plant.step(0.05, torque=1e308)
        message = str(info.value)
        assert message.startswith("fmi2DoStep from t = 0.0 by 0.05 failed: fmi2DoStep: ")
        assert "non-finite" in message and "\n" not in message
    assert capfd.readouterr().out == ""


# -- the CLI ----------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, named", [
    (["hb", "--amplitude", "1e308", "--omega", "1"], "A=1e+308"),
    (["feedforward", "--vnet", "1e300", "--omega", "1"], "vnet=1e+300"),
    (["sweep", "--amplitude", "1", "--omega", "1", "--out", "/dev/null/x"], "/dev/null/x"),
    (["reproduce", "--out", "/dev/null/x", "--quiet"], "/dev/null/x"),
])
def test_cli_failures_are_one_line_naming_the_value(capsys, argv, named):
    assert main([*argv, "--json"]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert captured.out == "" and len(err) == 1, captured
    assert err[0].startswith(f"sleigh {argv[0]}: error:") and named in err[0], err


def test_cli_json_writes_non_finite_numbers_as_null(capsys, monkeypatch):
    from harness.cli import analysis as cli_analysis

    monkeypatch.setattr(cli_analysis, "_hb", lambda args: {"a": math.nan, "b": [1.0, math.inf]})
    parser_main = main(["hb", "--amplitude", "2", "--omega", "1", "--json"])
    assert parser_main == 0
    assert json.loads(capsys.readouterr().out) == {"a": None, "b": [1.0, None]}


def test_binary_sweep_csv_is_a_sweep_error(tmp_path):
    path = tmp_path / "sweep.csv"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SweepError, match="not a sweep CSV"):
        read_rows(path)
