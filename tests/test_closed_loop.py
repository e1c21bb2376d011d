"""run_closed_loop with a controller written here (open-loop 2 sin t with its exact
derivatives), through the FMI 2.0 and FMI 3.0 FMUs, against an independent scipy DOP853
integration of the paper's equations (helpers/reference_model.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from harness import (Controller, ControllerError, InputError, TorqueCommand, open_plant,
                     run_closed_loop)
from harness.simulation import communication_grid
from helpers.reference_model import reference, sine

STATES = ("u", "omega", "theta", "x", "y", "phi", "phi_dot")


class TwoSine:
    """tau = 2 sin t, with its exact first and second derivatives (Taylor over the step)."""

    def __init__(self) -> None:
        self.calls = 0

    def reset(self) -> None:
        self.calls = 0

    def command(self, t, outputs, step):
        assert set(STATES) <= set(outputs) and "kinetic_energy" in outputs
        self.calls += 1
        return TorqueCommand(2.0 * math.sin(t), 2.0 * math.cos(t), -2.0 * math.sin(t))


def _worst_error(fmu, step: float, duration: float = 20.0) -> float:
    grid = communication_grid(duration, step)
    controller = TwoSine()
    assert isinstance(controller, Controller)
    with open_plant(fmu) as plant:
        run = run_closed_loop(plant, controller, grid)
    assert controller.calls == grid.size
    np.testing.assert_array_equal(run.torque, 2.0 * np.sin(grid))
    expected = reference(grid, sine(2.0, 1.0))
    actual = np.column_stack([run.outputs[name] for name in STATES])
    return float(np.max(np.abs(actual - expected)))


def test_fmi2_with_input_derivatives_matches_scipy(fmu_path):
    error = _worst_error(fmu_path, 0.01)
    print(f"FMI 2.0, step 0.01, exact Taylor derivatives: worst state error {error:.2e}")
    assert error <= 1e-6


def test_fmi3_zero_order_hold_is_first_order(fmu3_path):
    """FMI 3.0 holds tau over each step: the error is O(h), measured as an order."""
    coarse, fine = _worst_error(fmu3_path, 0.02), _worst_error(fmu3_path, 0.01)
    order = math.log2(coarse / fine)
    print(f"FMI 3.0 zero-order hold: errors {coarse:.3e} (h = 0.02), {fine:.3e} (h = 0.01), "
          f"order {order:.3f}")
    assert 0.9 <= order <= 1.1
    assert fine > 1e-4  # it really is held (not an FMU with input derivatives)


def test_fmi3_plant_says_once_that_it_holds_the_torque(fmu3_path, caplog):
    caplog.set_level("INFO", logger="harness")
    with open_plant(fmu3_path) as plant:
        run_closed_loop(plant, TwoSine(), communication_grid(1.0, 0.1))
    notes = [r.getMessage() for r in caplog.records if "zero-order hold" in r.getMessage()]
    assert len(notes) == 1


def test_controller_without_command_is_refused(fmu_path):
    class NoCommand:
        def reset(self):
            pass

    with open_plant(fmu_path) as plant, pytest.raises(ControllerError, match="NoCommand"):
        run_closed_loop(plant, NoCommand(), [0.0, 0.1])


def test_non_finite_command_is_refused_with_the_time(fmu_path):
    class Blows:
        def reset(self):
            pass

        def command(self, t, outputs, step):
            return TorqueCommand(math.nan if t > 0.15 else 0.0)

    with open_plant(fmu_path) as plant, pytest.raises(ControllerError, match="t = 0.2"):
        run_closed_loop(plant, Blows(), [0.0, 0.1, 0.2, 0.3])


@pytest.mark.parametrize("grid", [[], [0.0, 0.1, 0.1], [0.0, math.inf], [[0.0, 1.0]]])
def test_bad_grid_is_an_input_error(fmu_path, grid):
    with open_plant(fmu_path) as plant, pytest.raises(InputError):
        run_closed_loop(plant, TwoSine(), grid)


def _sleigh_turn(fmu, *extra: str) -> tuple[dict, str]:
    import json
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "harness", "turn", "--fmu", str(fmu),
                           "--step", "0.01", "--json", *extra],
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout), done.stderr


def test_turn_through_the_fmi3_fmu(fmu_path, fmu3_path):
    """`sleigh turn --fmu dist/ChaplyginSleigh-fmi3.fmu --step 0.01 --json` (issue 8).

    At 300 s neither FMU's period-mean heading is within 1e-3 rad of pi/2: the integral
    loop is still settling (3.2e-3 rad off, T_I = -6e-5 N m, for FMI 2.0 and 3.0 alike).
    So the 300 s run is held against the FMI 2.0 run (zero-order hold vs. input
    derivatives: 1.0e-5 rad apart) and the 2 % band, and a 450 s run against 1e-3 rad."""
    fmi3, stderr = _sleigh_turn(fmu3_path)
    fmi2, _ = _sleigh_turn(fmu_path)
    print(f"FMI 3.0 turn at step 0.01: {fmi3}; FMI 2.0: {fmi2}")
    assert stderr.count("zero-order hold") == 1
    assert abs(fmi3["heading_final"] - fmi2["heading_final"]) <= 1e-4
    assert abs(fmi3["settling_time"] - fmi2["settling_time"]) <= 0.05
    assert abs(fmi3["heading_final"] - math.pi / 2) <= 0.02 * math.pi / 2
    longer, _ = _sleigh_turn(fmu3_path, "--duration", "450")
    assert abs(longer["heading_final"] - math.pi / 2) <= 1e-3
