"""A second FMI 2.0 importer: OSP libcosim (libcosimpy) runs
dist/ChaplyginSleigh.fmu open loop and in closed loop with the torque
overridden from Python at every step (a manipulator), and agrees with fmpy.

libcosim drives the FMU its own way: times are integer nanoseconds,
initial values go in between fmi2EnterInitializationMode and
fmi2ExitInitializationMode, and it never calls fmi2SetRealInputDerivatives,
so an overridden input is held constant over each step."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

libcosim = pytest.importorskip("libcosimpy")
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

from helpers.fmu_host import STATE_VRS, VR, make_host, run_cs  # noqa: E402

NS = 1_000_000_000

# libcosim is a C++ library: under ./build.sh sanitize its exceptions and
# allocations go through the preloaded ASan runtime.  It is not the code
# under test there, so the sanitizer run leaves it out.
pytestmark = pytest.mark.skipif(bool(os.environ.get("SLEIGH_SANITIZED")),
                                reason="libcosim itself is not built for the sanitizers")


class Cosim:
    """One libcosim execution with one sleigh slave, an override manipulator
    and a last-value observer."""

    def __init__(self, fmu_path, step: float, initial: dict[str, float]):
        log_output_level(CosimLogLevel.WARNING)
        self.step_ns = round(step * NS)
        assert self.step_ns == step * NS
        self.execution = CosimExecution.from_step_size(step_size=self.step_ns)
        self.slave = CosimLocalSlave(fmu_path=str(fmu_path), instance_name="sleigh")
        self.index = self.execution.add_local_slave(local_slave=self.slave)
        self.observer = CosimObserver.create_last_value()
        self.execution.add_observer(observer=self.observer)
        self.manipulator = CosimManipulator.create_override()
        self.execution.add_manipulator(manipulator=self.manipulator)
        for name, value in initial.items():
            assert self.execution.real_initial_value(slave_index=self.index,
                                                     variable_reference=VR[name], value=value)

    def states(self) -> np.ndarray:
        return np.array(self.observer.last_real_values(slave_index=self.index,
                                                       variable_references=STATE_VRS))

    def set_tau(self, value: float) -> None:
        assert self.manipulator.slave_real_values(slave_index=self.index,
                                                  variable_references=[VR["tau"]], values=[value])

    def step(self) -> None:
        assert self.execution.step()

    def time(self) -> float:
        return self.execution.status().current_time / NS


def test_open_loop_matches_fmpy(fmu_path, unzipped, model_description):
    """Built-in forcing A = 2, Omega = 1, 50 s at 0.1 s: to 1e-9."""
    start = {"forcing_amplitude": 2.0, "forcing_frequency": 1.0}
    cosim = Cosim(fmu_path, 0.1, start)
    rows = [cosim.states()]
    for _ in range(500):
        cosim.step()
        rows.append(cosim.states())
    assert cosim.time() == 50.0
    host = make_host(unzipped, model_description, start=start)
    try:
        _, expected = run_cs(host, 50.0, 0.1)
    finally:
        host.free()
    error = np.max(np.abs(np.array(rows) - expected))
    print("libcosim vs fmpy, open loop:", error)
    assert error <= 1e-9


def _turn_amplitude() -> float:
    from harness.analysis.feedforward import solve_feedforward

    return solve_feedforward(0.2, 1.0, sign=-1).amplitude


def _closed_loop(step_fn, states_fn, set_tau_fn, amplitude: float, step: float, duration: float):
    """The turn controller of harness.control (tau = A sin t + T_I, K_I =
    0.003, T = 2 pi, from rest), with the feedforward A sin t done by the
    FMU's built-in forcing (exact inside the integrator) and T_I, which
    varies slowly, held over each step at its midpoint value
    T_I + (h/2) dT_I/dt: libcosim has no input derivatives."""
    from harness.control import HeadingReference
    from helpers.integral_reference import IntegralLawReference

    controller = IntegralLawReference(0.003, 2.0 * math.pi, HeadingReference())
    n = int(round(duration / step))
    rows = np.empty((n + 1, 7))
    for k in range(n + 1):
        s = states_fn()
        rows[k] = s
        if k == n:
            break
        sample = controller.update(k * step, float(s[2]), float(s[1]), step)
        set_tau_fn(sample.integral_torque + 0.5 * step * sample.integral_torque_rate)
        step_fn()
    return rows


@pytest.fixture(scope="module")
def harness_turn():
    """The harness's own fmpy run of the turn scenario (Section 6.2)."""
    from harness.simulation import TurnConfig, run_turn

    return run_turn(TurnConfig())


def test_closed_loop_manipulator_matches_the_harness_turn(fmu_path, unzipped, model_description,
                                                          harness_turn):
    """The first 60 s of the turn: libcosim at h = 0.01 s with the torque
    overridden every step, against (1) the same loop through fmpy, to 1e-9,
    and (2) the harness's run_turn (fmpy, h = 0.05 s, input derivatives), at
    its communication points, to 2e-6: what is left is the O(h^2) error of
    holding T_I over a step (measured: theta 8e-8 rad, phi 7e-7 rad)."""
    step, duration = 0.01, 60.0
    amplitude = harness_turn.amplitude
    assert amplitude == pytest.approx(-1.1403253, abs=1e-7)
    start = {"forcing_amplitude": amplitude, "forcing_frequency": 1.0}
    cosim = Cosim(fmu_path, step, start)
    rows = _closed_loop(cosim.step, cosim.states, cosim.set_tau, amplitude, step, duration)
    assert cosim.time() == duration

    host = make_host(unzipped, model_description, start=start)
    t = [0.0]

    def fmpy_step():
        host.fmu.doStep(currentCommunicationPoint=t[0], communicationStepSize=step)
        t[0] += step
    try:
        same = _closed_loop(fmpy_step, host.states,
                            lambda v: host.fmu.setReal([VR["tau"]], [v]), amplitude, step,
                            duration)
    finally:
        host.free()
    tight = np.max(np.abs(rows - same))

    harness_step = harness_turn.config.step
    keep = harness_turn.time <= duration + 1e-9
    assert np.allclose(harness_turn.time[keep], harness_step * np.arange(keep.sum()), atol=1e-9)
    names = ["u", "omega", "theta", "x", "y", "phi", "phi_dot"]
    expected = np.column_stack([getattr(harness_turn, n)[keep] for n in names])
    stride = int(round(harness_step / step))
    errors = np.max(np.abs(rows[::stride] - expected), axis=0)
    print("libcosim vs the same fmpy loop:", tight)
    print("libcosim vs harness run_turn:", dict(zip(names, errors)))
    assert tight <= 1e-9
    # The controller did something (|T_I| > 1e-3 N m in the start-up).
    assert np.max(np.abs(harness_turn.integral_torque[keep])) > 1e-3
    assert np.all(errors <= 2e-6), dict(zip(names, errors))
