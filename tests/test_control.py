"""Integral heading control (paper Section 6): the sliding-window integral, the FMU closed
loop against an independent scipy closed loop, the open-loop runner and the CLI errors."""
from __future__ import annotations

import bisect
import json
import math
import subprocess

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from harness.control import HeadingReference, HermiteHistory, IntegralHeadingController
from harness.errors import ScenarioError
from harness.simulation import TurnConfig, run_turn, settling_time, simulate_open_loop
from helpers.integral_reference import IntegralLawReference
from helpers.reference_model import ALPHA, B, C, I_BODY, I_ROTOR, M, reference, sine

from helpers.paths import ROOT  # noqa: E402
SLEIGH = ROOT / ".venv" / "bin" / "sleigh"


# -- the sliding-window integral ---------------------------------------------

CUBIC = np.polynomial.Polynomial([0.3, -1.2, 0.7, -0.05])


def _cubic_history(times: np.ndarray) -> HermiteHistory:
    history = HermiteHistory()
    slope = CUBIC.deriv()
    for t in times:
        history.append(float(t), float(CUBIC(t)), float(slope(t)))
    return history


def test_window_integral_is_exact_for_a_sampled_cubic():
    """Irregular samples, window edges between samples: the Hermite quadrature is exact."""
    rng = np.random.default_rng(7)
    times = np.concatenate(([0.0], np.sort(rng.uniform(0.0, 20.0, 300)), [20.0]))
    history = _cubic_history(times)
    antiderivative = CUBIC.integ()
    for start, end in [(0.013, 6.296), (3.3333, 9.6165), (12.0, 18.2832), (0.0, 20.0),
                       (7.77, 7.78)]:
        exact = antiderivative(end) - antiderivative(start)
        assert history.integral(start, end) == pytest.approx(exact, rel=1e-13, abs=1e-13)
    for t in (0.001, 4.4444, 19.999):
        assert history.value(t) == pytest.approx(CUBIC(t), rel=1e-13, abs=1e-13)
        assert history.slope(t) == pytest.approx(CUBIC.deriv()(t), rel=1e-12, abs=1e-12)


def test_window_before_the_first_sample_holds_the_initial_value():
    history = _cubic_history(np.linspace(0.0, 5.0, 51))
    exact = CUBIC(0.0) * 1.5 + CUBIC.integ()(2.0) - CUBIC.integ()(0.0)
    assert history.integral(-1.5, 2.0) == pytest.approx(exact, rel=1e-14)
    assert history.value(-1.0) == CUBIC(0.0) and history.slope(-1.0) == 0.0


def test_window_integral_of_a_sinusoid_converges_at_fourth_order():
    period = 2.0 * math.pi

    def window_error(step: float) -> float:
        history = HermiteHistory()
        times = np.arange(0.0, 30.0 + step / 2, step)
        for t in times:
            history.append(float(t), math.sin(1.3 * t) + 0.4, 1.3 * math.cos(1.3 * t))
        end = float(times[-1])
        start = end - period  # 2 pi is never a multiple of the step: edge between samples
        exact = (math.cos(1.3 * start) - math.cos(1.3 * end)) / 1.3 + 0.4 * period
        return abs(history.integral(start, end) - exact)

    coarse, fine = window_error(0.1), window_error(0.05)
    assert coarse < 1e-6 and fine < 2e-8  # h^4 T max|f""|/720 ~ 1e-7 at h = 0.1
    assert 12.0 < coarse / fine < 20.0, (coarse, fine)  # 2^4 = 16


def test_window_integral_does_not_drift():
    """Recomputed from the samples every time: no accumulated round-off after 40000 samples."""
    history = HermiteHistory()
    step, period = 0.05, 2.0 * math.pi
    for k in range(40001):
        t = k * step
        history.append(t, 1000.0 + math.sin(t), math.cos(t))
    end = 40000 * step
    exact = 1000.0 * period + (math.cos(end - period) - math.cos(end))
    assert abs(history.integral(end - period, end) - exact) < 1e-9


def test_reference_step_is_integrated_analytically():
    ref = HeadingReference(before=0.2, after=1.7, switch_time=150.0)
    assert ref.integral(140.0, 149.0) == pytest.approx(0.2 * 9.0, rel=1e-15)
    assert ref.integral(147.5, 153.25) == pytest.approx(0.2 * 2.5 + 1.7 * 3.25, rel=1e-15)
    assert ref.integral(151.0, 157.0) == pytest.approx(1.7 * 6.0, rel=1e-15)
    assert ref.value(149.999) == 0.2 and ref.value(150.0) == 1.7


def test_controller_output_is_exact_for_a_cubic_heading_across_the_reference_jump():
    """T_I (25)-(26) and its two derivatives, with theta_r's jump inside the window."""
    gain, period, switch = 0.003, 2.0 * math.pi, 10.0
    ref = HeadingReference(before=0.0, after=0.5 * math.pi, switch_time=switch)
    controller = IntegralLawReference(gain, period, ref)
    slope, antiderivative = CUBIC.deriv(), CUBIC.integ()
    times = np.arange(0.0, 14.0 + 1e-9, 0.07)
    for i, t in enumerate(times):
        h = times[i + 1] - t if i + 1 < times.size else 0.07
        sample = controller.update(float(t), float(CUBIC(t)), float(slope(t)), float(h))
    t, start = float(times[-1]), float(times[-1]) - period  # start < switch < t
    assert start < switch < t
    ref_integral = 0.5 * math.pi * (t - switch)
    error = antiderivative(t) - antiderivative(max(start, 0.0)) + CUBIC(0.0) * max(0.0, -start)
    error -= ref_integral
    assert sample.heading_error_integral == pytest.approx(error, rel=1e-12)
    assert sample.integral_torque == pytest.approx(-gain * error, rel=1e-12)
    rate = -gain * ((CUBIC(t) - 0.5 * math.pi) - (CUBIC(start) - 0.0))
    assert sample.integral_torque_rate == pytest.approx(rate, rel=1e-12)
    accel = -gain * (slope(t) - slope(start))
    assert sample.integral_torque_accel == pytest.approx(accel, rel=1e-12)


# -- the closed loop through the FMU against scipy ---------------------------

def _scipy_closed_loop(amplitude: float, ki: float, omega: float, turn_time: float,
                       duration: float, heading_after: float):
    """Reduced dynamics (6)-(8) plus z' = theta - theta_r, integrated by DOP853 with the
    method of steps: T_I(t) = -K_I (z(t) - z(t - T)), z(t - T) from the dense output of
    previous segments (z = 0 before t = 0, the sleigh at rest).  Independent of harness."""
    period = 2.0 * math.pi / omega
    cuts = sorted({k * period for k in range(1, int(duration / period) + 1)}
                  | {turn_time, turn_time + period, duration})
    bounds = [0.0] + [t for t in cuts if 0.0 < t <= duration]
    starts, pieces = [], []

    def z_at(s: float) -> float:
        if s <= 0.0:
            return 0.0
        return float(pieces[bisect.bisect_right(starts, s) - 1](s)[3])

    state = np.zeros(4)
    for a, b in zip(bounds[:-1], bounds[1:]):
        theta_r = heading_after if 0.5 * (a + b) >= turn_time else 0.0

        def rhs(t, s):
            u, w, th, z = s
            tau = amplitude * math.sin(omega * t) - ki * (z - z_at(t - period))
            return [B * w * w - (C / M) * u, (-M * B * u * w + tau) / ALPHA, w, th - theta_r]

        sol = solve_ivp(rhs, (a, b), state, method="DOP853", rtol=1e-12, atol=1e-13,
                        dense_output=True)
        assert sol.success, sol.message
        starts.append(a)
        pieces.append(sol.sol)
        state = sol.y[:, -1]

    def period_mean_heading(t: float) -> float:
        lo = t - period
        theta_r_integral = heading_after * max(0.0, t - max(lo, turn_time))
        return (z_at(t) - z_at(lo) + theta_r_integral) / period

    return period_mean_heading


@pytest.fixture(scope="module")
def turn():
    return run_turn(TurnConfig())


def test_turn_matches_an_independent_scipy_closed_loop(turn):
    config = turn.config
    mean_heading = _scipy_closed_loop(turn.amplitude, config.ki, config.forcing_frequency, config.turn_time,
                                      config.duration, config.heading_after)
    expected = np.array([mean_heading(t) for t in turn.time])
    error = np.max(np.abs(turn.theta_mean - expected))
    print(f"max |theta_mean(FMU) - theta_mean(scipy)| = {error:.3e} rad")
    assert error < 1e-3
    assert error < 1e-6  # what it actually is (~1.4e-8 at h = 0.05 s)


def test_turn_behaves_as_in_the_paper(turn):
    """Fig. 7-8: heading held at 0, then turned to pi/2; T_I small and back to ~0."""
    assert turn.amplitude == pytest.approx(-1.1403, abs=5e-5)
    assert abs(turn.heading_before_turn) < 0.02
    assert abs(turn.heading_final - 0.5 * math.pi) < 0.02
    assert 50.0 < turn.settling_time < 110.0  # paper: "approximately 90 s"
    assert turn.peak_integral_torque < 0.05 * abs(turn.amplitude)
    assert abs(turn.final_integral_torque) < 1e-3
    assert turn.vnet == pytest.approx(0.2, abs=2e-3)
    total = turn.amplitude * np.sin(turn.config.forcing_frequency * turn.time) + turn.integral_torque
    assert np.max(np.abs(turn.torque - total)) < 1e-12


def test_turn_does_not_depend_on_the_communication_step(turn):
    finer = run_turn(TurnConfig(step=0.025))
    common = np.isin(np.round(finer.time, 9), np.round(turn.time, 9))
    assert np.count_nonzero(common) == turn.time.size
    assert np.max(np.abs(finer.theta_mean[common] - turn.theta_mean)) < 1e-7
    assert abs(finer.settling_time - turn.settling_time) < 1e-3


def test_settling_time_interpolates_the_band_crossing():
    time = np.arange(0.0, 10.0, 1.0)
    signal = np.array([0.0, 0.0, 0.5, 0.8, 0.95, 0.97, 1.01, 0.99, 1.0, 1.0])
    assert settling_time(time, signal, 1.0, 1.0, 0.04) == pytest.approx(4.0 + 1 / 2 - 1.0)
    assert math.isnan(settling_time(time, np.zeros(10), 1.0, 1.0, 0.04))


@pytest.mark.parametrize("kwargs", [dict(ki=-1.0), dict(duration=math.inf),
                                    dict(turn_time=300.0), dict(step=0.0), dict(step=1.0),
                                    dict(vnet=float("nan"))])
def test_bad_turn_config_is_rejected(kwargs):
    with pytest.raises(ScenarioError):
        TurnConfig(**kwargs)


# -- open loop ------------------------------------------------------------------

def test_open_loop_matches_the_reference_model():
    run = simulate_open_loop(2.0, 1.0, 20.0, 0.1)
    expected = reference(run.time, sine(2.0, 1.0))
    states = np.column_stack([run.u, run.omega, run.theta, run.x, run.y, run.phi, run.phi_dot])
    assert np.max(np.abs(states - expected)) < 1e-7
    x_rate = run.u * np.cos(run.theta) - run.omega * B * np.sin(run.theta)
    y_rate = run.u * np.sin(run.theta) + run.omega * B * np.cos(run.theta)
    energy = 0.5 * M * (x_rate**2 + y_rate**2) + 0.5 * I_BODY * run.omega**2 \
        + 0.5 * I_ROTOR * (run.omega + run.phi_dot)**2   # paper (1)
    assert np.max(np.abs(run.kinetic_energy - energy)) < 1e-10


# -- CLI --------------------------------------------------------------------------

def _sleigh(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(SLEIGH), *args], capture_output=True, text=True, timeout=120,
                          cwd=ROOT)


@pytest.mark.parametrize("args, named", [
    (("--ki", "-1"), "'-1'"), (("--ki", "nan"), "'nan'"), (("--duration", "inf"), "'inf'"),
    (("--turn-time", "-5"), "'-5'"), (("--turn-time", "300"), "turn_time (300 s)"),
    (("--turn-time", "400", "--duration", "300"), "turn_time (400 s)"),
    (("--step", "1"), "step (1 s)"),
    (("--fmu", "/nonexistent/ChaplyginSleigh.fmu"), "/nonexistent/ChaplyginSleigh.fmu"),
    # the FMU's own explanation, not fmpy's "failed with status 2", and nothing else printed
    (("--ki", "1e300", "--duration", "20", "--turn-time", "10"), "derivatives became non-finite"),
])
def test_turn_cli_errors_are_one_line_with_exit_status_2(args, named):
    done = _sleigh("turn", *args, "--json")
    assert done.returncode == 2, done
    assert done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert lines[0].startswith("sleigh turn: error:")
    assert named in lines[0], lines[0]


def test_turn_cli_prints_exactly_the_summary_keys():
    done = _sleigh("turn", "--duration", "200", "--turn-time", "100", "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert list(result) == ["heading_before_turn", "heading_final", "settling_time", "vnet",
                            "peak_integral_torque"]
    assert all(isinstance(v, float) for v in result.values())


@pytest.mark.parametrize("window", [2 * math.pi, 0.37, 50.0])
def test_trailing_window_equals_the_full_recomputation(window):
    """The O(1) running window against HermiteHistory.integral (math.fsum over the stored
    samples) at every point of a long irregular run: no drift, to 1e-13."""
    from harness.control.schedule import TrailingWindow

    rng = np.random.default_rng(3)
    history = HermiteHistory()
    trailing = TrailingWindow(history, window)
    t, worst = 0.0, 0.0
    for k in range(20000):
        t += float(rng.uniform(0.01, 0.08))
        value = 3.0 * math.sin(0.7 * t) + 0.01 * t + 1e3 * (k == 5000)
        history.append(t, value, 2.1 * math.cos(0.7 * t) + 0.01)
        fast, _ = trailing.integral()
        full = history.integral(t - window, t)
        worst = max(worst, abs(fast - full) / max(1.0, abs(full)))
    assert worst <= 1e-13, worst


@pytest.mark.parametrize("window", [2 * math.pi, 0.37])
def test_period_means_at_every_step_are_the_exact_trailing_means(window):
    """PeriodMeans.update (its three running windows advanced together) at every sample of a
    long irregular run: theta_bar and omega_bar against the closed-form trailing mean of a
    cubic heading (its Hermite interpolant is exact; the heading held at theta(0) before
    t = 0), x_bar, y_bar and their rates against the full recomputation (PeriodMeans.at,
    math.fsum over the stored samples), to 1e-12."""
    from harness.control import PeriodMeans

    c = (0.3, -0.02, 4e-4, -2e-6)

    def theta(t):
        return c[0] + c[1] * t + c[2] * t * t + c[3] * t ** 3

    def primitive(t):
        return c[0] * t + c[1] * t * t / 2 + c[2] * t ** 3 / 3 + c[3] * t ** 4 / 4

    means = PeriodMeans(window, 0.35)
    rng = np.random.default_rng(5)
    t, worst = 0.0, 0.0
    for k in range(3000):
        if k:
            t += float(rng.uniform(0.01, 0.08))
        outputs = {"u": 0.2 + 0.1 * math.sin(t), "omega": c[1] + 2 * c[2] * t + 3 * c[3] * t * t,
                   "theta": theta(t), "x": 0.2 * t + 0.1 * math.sin(2 * t), "y": math.cos(t)}
        mean = means.update(t, outputs)
        start = max(t - window, 0.0)
        exact = (primitive(t) - primitive(start) + c[0] * max(window - t, 0.0)) / window
        slope_then = c[1] + 2 * c[2] * start + 3 * c[3] * start * start if t > window else 0.0
        full = means.at(t)
        errors = (mean.theta - exact, mean.omega - (theta(t) - theta(start)) / window,
                  mean.omega_rate - (outputs["omega"] - slope_then) / window,
                  mean.x - full.x, mean.y - full.y, mean.x_rate - full.x_rate,
                  mean.y_rate - full.y_rate)
        worst = max(worst, max(abs(e) for e in errors))
    assert worst <= 1e-12, worst


def test_the_integral_law_is_the_c_core_and_the_written_out_law_reproduces_it():
    """harness.control.IntegralHeadingController is the controller FMU's C core (law
    integral); in the closed loop with the FMU it gives the heading of the law written out
    in Python (tests/helpers/integral_reference.py) across the reference's jump."""
    from harness.control import ControllerCore, SinusoidalFeedforward, SumOfControllers
    from harness.fmu.plant import open_plant
    from harness.simulation.grid import communication_grid
    from harness.simulation.loop import run_closed_loop
    from helpers.paths import FMU_PATH

    ref = HeadingReference(0.0, 0.5 * math.pi, 20.0)
    period, duration = 2.0 * math.pi, 40.0
    grid = communication_grid(duration, 0.05, breakpoints=[20.0, 20.0 + period])
    core = IntegralHeadingController(0.003, period, ref, stop_time=duration)
    assert isinstance(core, ControllerCore) and core.law == "integral"
    headings = []
    for law in (core, IntegralLawReference(0.003, period, ref)):
        with open_plant(FMU_PATH) as plant:
            run = run_closed_loop(plant, SumOfControllers([SinusoidalFeedforward(-1.1403, 1.0),
                                                           law]), grid)
        headings.append(run.outputs["theta"])
    assert np.max(np.abs(headings[0] - headings[1])) <= 1e-10
    with open_plant(FMU_PATH) as plant:
        open_loop = run_closed_loop(plant, SinusoidalFeedforward(-1.1403, 1.0), grid)
    assert abs(headings[0][-1] - open_loop.outputs["theta"][-1]) > 1e-3  # the law acted
