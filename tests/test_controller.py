"""The controller FMU (dist/SleighController.fmu) against independent truth:

* the integral law written out in Python (tests/helpers/integral_reference.py) plus the
  harness's SinusoidalFeedforward on a synthetic heading signal: torque, rate and
  acceleration at every point;
* the window against the full correctly rounded recomputation (HermiteHistory.integral,
  math.fsum) over a long run (re-anchoring keeps it from drifting);
* the PD law and the saturation against their definitions evaluated from
  HermiteHistory;
* FMU state and serialisation: a restored or deserialised instance continues bit for bit;
* the value references and GUID of the C code against the model description.
"""
from __future__ import annotations

import math
import re
from xml.etree import ElementTree

import numpy as np
import pytest

from harness.control import (HeadingReference, HermiteHistory, SinusoidalFeedforward,
                             SumOfControllers)
from harness.simulation.grid import communication_grid
from helpers.integral_reference import IntegralLawReference
from helpers.controller_host import GUID, OUTPUTS, VR, heading_signal, make_controller
from helpers.paths import C_CONTROLLER, ROOT

PERIOD = 2.0 * math.pi
TURN = {"forcing_amplitude": -1.1403, "forcing_frequency": 1.0, "ki": 0.003, "turn_time": 150.0,
        "heading_before": 0.0, "heading_after": 0.5 * math.pi, "communication_step": 0.05}


def drive(host, grid, signal=heading_signal):
    """Feed signal at every grid point; (outputs, derivatives) per point (inputs set,
    outputs read, then the step)."""
    outs, ders = [], []
    for k, t in enumerate(grid):
        theta, omega = signal(t)
        host.set(theta=theta, omega=omega)
        outs.append(host.get(*OUTPUTS))
        ders.append(host.derivatives())
        if k + 1 < len(grid):
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=grid[k + 1] - t)
    return np.array(outs), np.array(ders)


def python_reference(grid, amplitude=TURN["forcing_amplitude"], ki=TURN["ki"]):
    controller = SumOfControllers([
        SinusoidalFeedforward(amplitude, 1.0),
        IntegralLawReference(ki, PERIOD, HeadingReference(0.0, 0.5 * math.pi, 150.0))])
    rows, means = [], []
    for k, t in enumerate(grid):
        theta, omega = heading_signal(t)
        h = grid[k + 1] - t if k + 1 < len(grid) else 0.0
        command = controller.command(t, {"theta": theta, "omega": omega}, h)
        rows.append((command.value, command.rate, command.accel))
        means.append(controller.observations()["theta_mean"])
    return np.array(rows), np.array(means)


def test_the_turn_law_equals_the_harness_controllers():
    """tau, its rate and acceleration and theta_mean at every point of the turn's grid
    (the reference's kinks at 150 s and 150 s + T inserted) equal the Python controllers'
    to rounding; the harness master's agreement with `sleigh turn` rests on this."""
    grid = communication_grid(300.0, 0.05, breakpoints=(150.0, 150.0 + PERIOD))
    host = make_controller(TURN, stop_time=300.0)
    try:
        outs, ders = drive(host, grid)
    finally:
        host.free()
    expected, means = python_reference(grid)
    scale = np.max(np.abs(expected), axis=0)
    last = len(grid) - 1  # the last point: no coming step (the harness sends no derivatives)
    errors = [np.max(np.abs(outs[:, 0] - expected[:, 0])) / scale[0],
              np.max(np.abs(ders[:last, 0] - expected[:last, 1])) / scale[1],
              np.max(np.abs(ders[:last, 1] - expected[:last, 2])) / scale[2],
              np.max(np.abs(outs[:, 1] - means))]
    print(f"controller FMU vs harness controllers, relative: tau {errors[0]:.2g}, rate "
          f"{errors[1]:.2g}, accel {errors[2]:.2g}; theta_mean {errors[3]:.2g} rad")
    assert max(errors[:3]) < 1e-12 and errors[3] < 1e-13


def test_window_is_exact_and_does_not_drift():
    """100 000 samples of irregular steps (30 re-anchorings per window... over 390 periods):
    theta_mean equals the correctly rounded integral of the Hermite interpolant
    (HermiteHistory.integral, math.fsum) / T to 1e-13 at every point."""
    rng = np.random.default_rng(12)
    steps = rng.uniform(0.005, 0.045, 100_000)
    grid = np.concatenate([[0.0], np.cumsum(steps)])
    host = make_controller({**TURN, "communication_step": 0.0})
    history = HermiteHistory()
    worst = 0.0
    try:
        for k, t in enumerate(grid):
            theta, omega = heading_signal(t)
            host.set(theta=theta, omega=omega)
            history.append(t, theta, omega)
            if k % 97 == 0 or k == len(grid) - 1:
                mean = host.get("theta_mean")[0]
                exact = history.integral(t - PERIOD, t) / PERIOD
                worst = max(worst, abs(mean - exact) / max(1.0, abs(exact)))
            if k + 1 < len(grid):
                host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=grid[k + 1] - t)
    finally:
        host.free()
    print(f"window vs full recomputation over {len(grid)} samples: {worst:.2g} (relative)")
    assert worst < 1e-13


def test_pd_law_and_saturation_follow_their_definitions():
    """law 2: T_I = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-limit) with
    theta_bar, omega_bar = (theta(t) - theta(t-T))/T from the Hermite interpolant, the
    reference taken over the coming step; the integral law clipped the same way."""
    kp, kd, limit = 0.12, 0.6, 0.05
    grid = communication_grid(200.0, 0.05, breakpoints=(150.0, 150.0 + PERIOD))
    for law in (1, 2):
        host = make_controller({**TURN, "law": law, "kp": kp, "kd": kd, "torque_limit": limit,
                                "forcing_amplitude": 0.0}, stop_time=200.0)
        history = HermiteHistory()
        clipped = 0
        try:
            for k, t in enumerate(grid[:-1]):
                theta, omega = heading_signal(t)
                host.set(theta=theta, omega=omega)
                history.append(t, theta, omega)
                h = grid[k + 1] - t
                theta_r = 0.5 * math.pi if t + 0.5 * h >= 150.0 else 0.0
                mean = history.integral(t - PERIOD, t) / PERIOD
                if law == 2:
                    start = max(t - PERIOD, 0.0)
                    past = history.value(start) if t - PERIOD >= 0.0 else history.value(0.0)
                    raw = -kp * (mean - theta_r) - kd * (theta - past) / PERIOD
                else:
                    reference = HeadingReference(0.0, 0.5 * math.pi, 150.0)
                    raw = -TURN["ki"] * (mean * PERIOD - reference.integral(t - PERIOD, t))
                expected = min(max(raw, -limit), limit)
                clipped += abs(raw) > limit
                got = host.get("heading_torque", "tau")
                assert got[0] == pytest.approx(expected, abs=1e-13), (law, t)
                assert got[1] == got[0]  # no feedforward
                host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        finally:
            host.free()
        assert clipped > 0, law  # the saturation was exercised


def test_law_none_is_the_feedforward_alone_with_exact_derivatives_at_step_0():
    host = make_controller({**TURN, "law": 0, "forcing_phase": 0.3, "communication_step": 0.0})
    t = 0.0  # accumulated as the FMU does
    try:
        for _ in range(200):
            host.set(theta=5.0, omega=1.0)
            tau, ti = host.get("tau", "heading_torque")
            rate, accel = host.derivatives()
            assert ti == 0.0
            assert tau == pytest.approx(-1.1403 * math.sin(t + 0.3), abs=1e-14)
            assert rate == pytest.approx(-1.1403 * math.cos(t + 0.3), abs=1e-14)
            assert accel == pytest.approx(1.1403 * math.sin(t + 0.3), abs=1e-14)
            host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.1)
            t = t + 0.1
    finally:
        host.free()


def _run_from(host, grid, k0):
    out = []
    for k in range(k0, len(grid) - 1):
        t = grid[k]
        theta, omega = heading_signal(t)
        host.set(theta=theta, omega=omega)
        out.append(host.get(*OUTPUTS) + host.derivatives())
        host.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=grid[k + 1] - t)
    return np.array(out)


def test_fmu_state_and_serialisation_continue_bit_for_bit():
    grid = communication_grid(60.0, 0.05)
    host = make_controller(TURN, stop_time=60.0)
    other = make_controller(initialize=False)
    try:
        _run_from(host, grid[:801], 0)          # to t = 40 s (past several re-anchorings)
        state = host.fmu.getFMUstate()
        blob = host.fmu.serializeFMUstate(state)
        first = _run_from(host, grid, 800)
        host.fmu.setFMUstate(state)
        again = _run_from(host, grid, 800)
        restored = other.fmu.deSerializeFMUstate(blob)
        other.fmu.setFMUstate(restored)
        elsewhere = _run_from(other, grid, 800)
        assert first.tobytes() == again.tobytes() == elsewhere.tobytes()
        host.fmu.freeFMUstate(state)
        other.fmu.freeFMUstate(restored)
    finally:
        host.free()
        other.free()


def test_c_tables_agree_with_the_model_description():
    header = (C_CONTROLLER / "controller_variables.h").read_text()
    c_vr = {name.lower(): int(value) for name, value in re.findall(r"CVR_(\w+) = (\d+)", header)}
    # The parameters' value references come from the parameter table.
    table = (C_CONTROLLER / "controller_parameters.h").read_text()
    rows = re.findall(r"P\(arg, CVR_(\w+), (\d+),", table)
    assert rows and not set(name.lower() for name, _ in rows) & set(c_vr)
    c_vr.update({name.lower(): int(value) for name, value in rows})
    # The arrays: FMI 3.0's one reference each, FMI 2.0's name[1] .. name[size] from the first.
    sizes = {name: int(value) for name, value in
             re.findall(r"#define (CONTROLLER_\w+_MAX) (\d+)", table)}
    arrays = re.findall(r"A\(arg, CVR_(\w+), (\d+), (\d+), (CONTROLLER_\w+_MAX), \w+,[\s\\]*"
                        r"\"(\w+)\"", table)
    assert [(a[0], a[3]) for a in arrays] == [
        ("SCHEDULE_TIME", "CONTROLLER_SCHEDULE_MAX"), ("SCHEDULE_HEADING", "CONTROLLER_SCHEDULE_MAX"),
        ("WAYPOINT_X", "CONTROLLER_WAYPOINT_MAX"), ("WAYPOINT_Y", "CONTROLLER_WAYPOINT_MAX")]
    assert sizes["CONTROLLER_SCHEDULE_MAX"] == 16 and sizes["CONTROLLER_WAYPOINT_MAX"] == 64
    c_vr2 = {k: v for k, v in c_vr.items() if k != "time"}  # FMI 2.0 has no "time"
    for enum, vr3, first, size, name in arrays:
        c_vr2.update({f"{name}[{i + 1}]": int(first) + i for i in range(sizes[size])})
        c_vr[enum.lower()] = int(vr3)
    assert c_vr2 == VR
    root3 = ElementTree.parse(ROOT / "fmu" / "controller" / "fmi3" / "modelDescription.xml").getroot()
    vr3 = {v.get("name"): int(v.get("valueReference")) for v in root3.find("ModelVariables")}
    assert vr3 == c_vr
    assert root3.get("instantiationToken") == GUID
    glue = (C_CONTROLLER / "controller_fmi2.c").read_text()
    assert f'#define GUID "{GUID}"' in glue


def test_a_time_beyond_the_grid_does_not_hang():
    """A fuzzer find: at t = 1e300 no multiple of communication_step is representable
    beyond t (the search for the next grid point never ended); the FMU now uses the exact
    Taylor derivatives there."""
    host = make_controller({**TURN, "law": 0}, start_time=1e300)
    try:
        tau = host.get("tau")[0]
        rate, accel = host.derivatives()
        assert tau == pytest.approx(-1.1403 * math.sin(1e300), abs=1e-12)
        assert rate == pytest.approx(-1.1403 * math.cos(1e300), abs=1e-12)
        host.fmu.doStep(currentCommunicationPoint=1e300, communicationStepSize=1e290)
    finally:
        host.free()
