"""Scenario options beyond the shipped files: the feedforward choices (K, "exact", a fixed A),
the integral law's saturation, law "none", and the PD law's derivative hand-off."""
from __future__ import annotations

import math

import numpy as np
import pytest

from harness.analysis.exact_feedforward import solve_exact_feedforward
from harness.analysis.feedforward import solve_feedforward
from harness.parameters import SleighParameters
from harness.scenarios import load_scenario, prepare, run_scenario

from helpers.shooting import scipy_limit_cycle

BASE = """\
[scenario]
duration = {duration}
[forcing]
{forcing}
[heading]
{heading}
"""


def _scenario(tmp_path, forcing, heading='law = "none"', duration=40.0, name="s"):
    path = tmp_path / f"{name}.toml"
    path.write_text(BASE.format(duration=duration, forcing=forcing, heading=heading))
    return load_scenario(path)


def test_feedforward_choices(tmp_path):
    fixed = prepare(_scenario(tmp_path, "amplitude = -1.25"))
    assert fixed.amplitude == -1.25
    k3 = prepare(_scenario(tmp_path, "vnet = 0.2\nharmonics = 3"))
    assert k3.amplitude == solve_feedforward(0.2, 1.0, harmonics=3).amplitude
    exact = prepare(_scenario(tmp_path, 'vnet = 0.2\nharmonics = "exact"'))
    assert exact.amplitude == solve_exact_feedforward(0.2, 1.0).amplitude
    assert abs(scipy_limit_cycle(exact.amplitude, 1.0)["vnet"] - 0.2) <= 1e-9


def test_model_parameters_design_the_feedforward(tmp_path):
    path = tmp_path / "model.toml"
    path.write_text("[scenario]\nduration = 40.0\n[model]\nI = 1.5\n[forcing]\nvnet = 0.2\n"
                    '[heading]\nlaw = "none"\n')
    scenario = load_scenario(path)
    assert scenario.plant == SleighParameters() and scenario.model.inertia == 1.5
    designed = solve_feedforward(0.2, 1.0, params=SleighParameters(inertia=1.5)).amplitude
    assert prepare(scenario).amplitude == designed


def test_law_none_has_no_heading_torque_or_reference(tmp_path):
    result = run_scenario(_scenario(tmp_path, "amplitude = -1.1403"))
    assert np.all(result.signals["heading_torque"] == 0.0)
    assert np.all(np.isnan(result.signals["theta_reference"]))
    assert result.metrics["settling_time"] is None and result.metrics["overshoot"] is None
    np.testing.assert_array_equal(result.signals["torque"], result.signals["feedforward_torque"])


def test_integral_law_saturates_at_the_torque_limit(tmp_path):
    heading = ('law = "integral"\nki = 0.003\ntorque_limit = 0.02\n'
               "reference = [[0.0, 0.0], [20.0, 1.5707963267948966]]")
    result = run_scenario(_scenario(tmp_path, "vnet = 0.2", heading, duration=60.0))
    torque = result.signals["heading_torque"]
    assert np.max(np.abs(torque)) == pytest.approx(0.02, abs=1e-15)
    assert np.sum(np.abs(torque) == 0.02) > 10


def test_pd_law_rate_is_the_derivative_of_its_torque():
    """The rate the PD law hands to the plant is dT_I/dt: on a smooth synthetic heading
    (theta = 0.4 sin(0.3 t) + 0.2 sin t, omega its derivative) it matches a central
    difference of the commanded T_I to O(h^2)."""
    from harness.control import PDHeadingController, ReferenceSchedule

    controller = PDHeadingController(0.12, 0.6, 2 * math.pi, ReferenceSchedule([(0.0, 0.1)]),
                                     wheel_offset=1.0)
    controller.reset()
    h = 0.01
    times = np.arange(0.0, 30.0 + h / 2, h)
    values, rates = [], []
    for t in times:
        theta = 0.4 * math.sin(0.3 * t) + 0.2 * math.sin(t)
        omega = 0.12 * math.cos(0.3 * t) + 0.2 * math.cos(t)
        command = controller.command(t, {"u": 0.0, "omega": omega, "theta": theta, "x": 0.0,
                                         "y": 0.0}, h)
        values.append(command.value)
        rates.append(command.rate)
    values, rates = np.array(values), np.array(rates)
    central = (values[2:] - values[:-2]) / (2 * h)
    inner = times[1:-1] > 2 * math.pi + 0.1           # the window is full
    assert np.max(np.abs(central[inner])) > 1e-2
    np.testing.assert_allclose(rates[1:-1][inner], central[inner], atol=1e-5)
