"""The shooting kernel (harness/native/shooting.c, harness/native/shooting.py): the FMU's
period maps and sampled periods of the limit-cycle shooting in one C call each.

* the warm Newton of a point (Newton with the FMU's variational monodromy, the stopping
  tests) in one C call gives the pure-Python loop's bits, along grid lines of warm starts,
  and within 1e-6 of scipy; a guess the FMU fails on falls back to the path from rest;
* kernel vs the pure-Python path (the library missing) vs an independent scipy DOP853
  shooting (tests/helpers/shooting.py) at hard points: large A, small Omega, A ~ 1e-3 --
  the two paths give the same numbers, both within 1e-6 of scipy;
* a small sweep's CSV is byte for byte the same on both paths but C_u and C_w, which the
  kernel measures with its own FFT (sleigh_cycle_measures): those agree to rounding, and
  the kernel's measures of known signals are their exact extrema and numpy's means;
* bad input to C is an error status (no FMI call, no crash); a failing FMI call inside a
  run is NaN (period maps) or one PlantError (the sampled period), and the plant stays
  usable; a library that is not the kernel is one line, exit 2.

Under ./build.sh sanitize the library is the ASan/UBSan build (SLEIGH_SHOOTING_LIB) and the
FMU the sanitized one."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from ctypes import c_double, c_uint

import numpy as np
import pytest

from harness.analysis.limit_cycle import find_limit_cycle
from harness.errors import PlantError
from harness.fmu.plant import ForcingSpec, open_plant
from harness.sweeps.rows import CSV_COLUMNS
from harness.native.shooting import (ABI, BAD_ARGUMENT, _Failure, default_shooting_library,
                                     shooting_kernel)
from helpers.native_runs import sleigh
from helpers.paths import FMU3_PATH, FMU_PATH
from helpers.shooting import scipy_limit_cycle

#: (A [N m], Omega [rad/s]): large A and small Omega (slow, large cycles), large A and large
#: Omega, and A ~ 1e-3 (a multiplier within 1e-6 of 1, tiny states).
HARD_POINTS = [(40.0, 0.5), (40.0, 20.0), (1e-3, 1.0), (25.0, 0.5)]


def _limit_cycle(amplitude: float, forcing_frequency: float, **env: str) -> dict:
    done = sleigh("limit-cycle", "--amplitude", repr(amplitude), "--omega", repr(forcing_frequency),
                  "--details", "--json", "--fmu", str(FMU_PATH), **env)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    result.pop("time_s")
    return result


@pytest.fixture(scope="module")
def plant():
    with open_plant(FMU_PATH) as p:
        yield p


def test_the_kernel_is_built_and_used_for_fmi2_only(plant):
    assert default_shooting_library().is_file()
    kernel = shooting_kernel(plant)
    assert kernel is not None and kernel._run is not None
    with open_plant(FMU3_PATH) as fmi3:
        assert shooting_kernel(fmi3) is None  # FMI 3.0: the Python path


@pytest.mark.parametrize("amplitude, forcing_frequency", HARD_POINTS)
def test_kernel_python_and_scipy_agree_at_hard_points(tmp_path, amplitude, forcing_frequency):
    kernel = _limit_cycle(amplitude, forcing_frequency)
    python = _limit_cycle(amplitude, forcing_frequency,
                          SLEIGH_SHOOTING_LIB=str(tmp_path / "no_kernel.so"))
    # The same FMI calls with the same arguments: the same numbers, but C_u and C_w (and the
    # hb_error made of them), whose interpolant the kernel transforms with its own radix-2
    # FFT and the Python path with numpy's: those agree to rounding.
    _assert_same_but_fft(kernel, python)
    assert kernel["hb_error"] == pytest.approx(python["hb_error"], rel=0, abs=1e-14)
    reference = scipy_limit_cycle(amplitude, forcing_frequency, relative=amplitude < 1e-2)
    assert kernel["converged"] and kernel["residual"] <= 1e-10
    # At A ~ 1e-3 the unsigned v_net holds the FMU's lateral drift over a period (~2e-9 m,
    # at its abs_tol; 1e-4 of v_net there, the same on both paths): as in
    # tests/test_shooting_edges.py, u_0 and the signed v_net are compared there.
    for key in ("u0", "vnet_signed") + (("vnet",) if amplitude >= 1e-2 else ()):
        assert kernel[key] == pytest.approx(reference[key], rel=1e-6), key
    if amplitude >= 1e-2:  # at A ~ 1e-3 (a multiplier 1 - 6e-7) the fixed point itself is
        # ill-conditioned: a period's error of 1e-15 moves it by ~2e-9 (5e-6 of w there)
        assert kernel["initial_state"] == pytest.approx(reference["initial_state"], rel=1e-6)


#: |C (kernel) - C (numpy)| <= FFT_AGREEMENT * (|u_0| + |C_u|), or that of w: the two FFTs'
#: rounding (an FFT's error is ~eps log2(N) of the signal's 2-norm; N = 4096 here). Measured:
#: <= 2.5e-13 of the signal's size (A = 1e-3, whose samples sit at the FMU's abs_tol).
FFT_AGREEMENT = 1e-12


def _assert_same_but_fft(kernel: dict, python: dict) -> None:
    """Every field equal, but C_u and C_w within the FFTs' rounding (and hb_error, checked
    by the caller)."""
    ignored = ("C_u", "C_w", "hb_error")
    assert {k: v for k, v in kernel.items() if k not in ignored} == \
        {k: v for k, v in python.items() if k not in ignored}
    assert abs(kernel["C_u"] - python["C_u"]) <= FFT_AGREEMENT * (abs(python["u0"]) + python["C_u"])
    assert abs(kernel["C_w"] - python["C_w"]) <= FFT_AGREEMENT * python["C_w"] + 1e-300


def _csv_rows(path) -> list[list[str]]:
    return [line.split(",") for line in path.read_text().strip().splitlines()[1:]]


def test_a_sweep_csv_is_the_same_on_both_paths(tmp_path):
    grid = ("--amplitude", "0:40:5", "--omega", "0.5:20:5", "--fmu", str(FMU_PATH))
    kernel = sleigh("sweep", *grid, "--workers", "1", "--out", str(tmp_path / "kernel"))
    python = sleigh("sweep", *grid, "--workers", "2", "--out", str(tmp_path / "python"),
                    SLEIGH_SHOOTING_LIB=str(tmp_path / "no_kernel.so"))
    assert kernel.returncode == 0 and python.returncode == 0, kernel.stderr + python.stderr
    ours, theirs = _csv_rows(tmp_path / "kernel" / "sweep.csv"), _csv_rows(tmp_path / "python" / "sweep.csv")
    assert len(ours) == 25 and all(row[-1] == "true" for row in ours)
    columns = CSV_COLUMNS
    for mine, other in zip(ours, theirs):  # the same bytes, but C_u and C_w to rounding
        record = {name: value for name, value in zip(columns, mine)}
        reference = {name: value for name, value in zip(columns, other)}
        _assert_same_but_fft({k: float(v) if k in ("u0", "C_u", "C_w") else v for k, v in record.items()},
                             {k: float(v) if k in ("u0", "C_u", "C_w") else v for k, v in reference.items()})


def test_one_period_map_is_one_fmu_period(plant):
    """The kernel's P(x) against the Python path's reset + fmi2DoStep + fmi2GetReal."""
    kernel = shooting_kernel(plant)
    forcing = ForcingSpec(amplitude=12.0, frequency=2.0, phase=0.0)
    period = math.pi
    states = np.array([[0.5, -0.25], [3.0, 1.0], [0.0, 0.0]])
    images, completed = kernel.period_maps(kernel.template(forcing), states, period)
    assert completed == [1, 1, 1]
    for state, image in zip(states, images):
        plant.reset(initial_state=tuple(state), forcing=forcing, start_time=0.0)
        plant.advance(period)
        assert np.array_equal(plant.state()[:2], image)
    assert plant.time == period


def _raw_run(kernel, **changes):
    """sleigh_shooting_run with valid arguments (one period map), some replaced."""
    starts = kernel.template(ForcingSpec(amplitude=1.0, frequency=1.0))
    rows = np.empty(2)
    vr = (c_uint * 2)(*kernel._uw_vr)
    arguments = dict(api=kernel._api, component=kernel._component, initialized=1,
                     start_vr=kernel._start_vr, start_count=kernel._start_count,
                     start_values=starts.ctypes.data, runs=1, times=None, step=2 * math.pi,
                     count=2, read_vr=vr, read_count=2, record_all=0, rows=rows.ctypes.data)
    arguments.update(changes)
    failure = _Failure()
    status = kernel._run(*arguments.values(), failure)
    return status, failure, rows


def test_bad_arguments_are_an_error_status_not_a_crash(plant):
    kernel = shooting_kernel(plant)
    assert kernel._run is not None and ABI == 4
    status, _, rows = _raw_run(kernel)
    assert status == 0 and np.all(np.isfinite(rows))
    nan_times = (c_double * 2)(0.0, math.nan)
    for bad in (dict(api=None), dict(component=None), dict(count=0), dict(runs=0),
                dict(step=math.nan), dict(step=math.inf), dict(times=nan_times),
                dict(start_values=None), dict(rows=None), dict(read_vr=None),
                dict(runs=1 << 40), dict(count=1 << 40), dict(read_count=1 << 20)):
        status, failure, _ = _raw_run(kernel, **bad)
        assert status == BAD_ARGUMENT and failure.status == BAD_ARGUMENT, bad
    with pytest.raises(PlantError, match="refused its arguments"):
        kernel.sample(kernel.template(ForcingSpec()), (0.0, 0.0), np.array([0.0, math.nan]))
    # the plant is untouched by refused calls and still shoots
    assert find_limit_cycle(2.0, 1.0, plant=plant, with_hb_error=False).converged


def test_a_failing_fmu_call_is_nan_or_one_plant_error_and_the_plant_goes_on(plant):
    kernel = shooting_kernel(plant)
    forcing = ForcingSpec(amplitude=2.0, frequency=1.0, phase=0.0)
    template = kernel.template(forcing)
    good = np.array([0.4, 0.1])
    states = np.array([good, [1e300, 1e300], [math.nan, 0.0], good])
    images, completed = kernel.period_maps(template, states, 2 * math.pi)
    assert np.all(np.isfinite(images[0])) and np.array_equal(images[0], images[3])
    assert np.all(np.isnan(images[1])) and np.all(np.isnan(images[2]))
    assert completed[0] == completed[3] == 1 and completed[1] == 0
    with pytest.raises(PlantError) as caught:
        kernel.sample(template, (1e300, 1e300), np.linspace(0.0, 2 * math.pi, 9))
    assert "\n" not in str(caught.value) and caught.value.function is not None
    again = find_limit_cycle(2.0, 1.0, plant=plant, with_hb_error=False)
    assert again.converged and again.residual <= 1e-10


def test_a_library_that_is_not_the_kernel_is_one_line_exit_2(tmp_path):
    bogus = tmp_path / "sleigh_shooting.so"
    bogus.write_bytes(b"not a shared library")
    done = sleigh("limit-cycle", "--amplitude", "2", "--omega", "1", "--fmu", str(FMU_PATH),
                  SLEIGH_SHOOTING_LIB=str(bogus))
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot load the shooting kernel" in lines[0], done.stderr


_FAILING_SAMPLE = """
import sys
from harness.analysis.limit_cycle import find_limit_cycle, sample_cycle
from harness.errors import PlantError
from harness.fmu.plant import Tolerances, open_plant
with open_plant(sys.argv[1]) as plant, open_plant(sys.argv[1], tolerances=Tolerances(rel_tol=0.0)) as bad:
    for call in (lambda: sample_cycle(plant, 2.0, 1.0, (1e300, 1e300), 16),
                 lambda: find_limit_cycle(2.0, 1.0, plant=bad)):
        try:
            call()
            print("no error")
        except PlantError as exc:
            print(exc, exc.function, exc.status)
    print(find_limit_cycle(2.0, 1.0, plant=plant, with_hb_error=False).u0)
"""


def test_a_failing_fmu_call_is_the_same_plant_error_on_both_paths(tmp_path):
    """A sampled period whose doStep fails, and a start the FMU rejects (rel_tol = 0): the
    same one-line PlantError from the kernel and from Python."""
    def run(**env: str) -> list[str]:
        environment = dict(os.environ, **env)
        done = subprocess.run([sys.executable, "-c", _FAILING_SAMPLE, str(FMU_PATH)],
                              capture_output=True, text=True, env=environment, timeout=120)
        assert done.returncode == 0, done.stderr
        return done.stdout.strip().splitlines()

    kernel = run()
    python = run(SLEIGH_SHOOTING_LIB=str(tmp_path / "no_kernel.so"))
    assert kernel == python, (kernel, python)
    assert kernel[0].startswith("fmi2DoStep from t = 0.0 by 0.39269908169872414 failed: ")
    assert kernel[0].endswith("fmi2DoStep Discard")
    assert kernel[1].startswith("the FMU rejected its start values: ")
    assert kernel[1].endswith("rel_tol must be finite and > 0 fmi2ExitInitializationMode Error")
    assert float(kernel[2]) > 0.0  # the plant shoots on afterwards


_WARM_CHAIN = """
import dataclasses
import sys
from harness.fmu.plant import open_plant
from harness.sweeps.blocks import Neighbours
from harness.analysis.limit_cycle import find_limit_cycle
lines = [[(40.0, 0.5 + 0.5 * k) for k in range(8)], [(2.0 * k, 0.5) for k in range(1, 9)],
         [(1e-3 * k, 1.0) for k in range(1, 5)]]
with open_plant(sys.argv[1]) as plant:
    for line in lines:
        neighbours = Neighbours()
        for amplitude, forcing_frequency in line:
            cycle = find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False,
                                     guess=neighbours.guess(amplitude, forcing_frequency))
            neighbours.add(cycle)
            print(repr(dataclasses.replace(cycle, C_u=None, C_w=None)))
            print(repr(cycle.u0), repr(cycle.C_u), repr(cycle.C_w))
"""


def _warm_chain(**env: str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", _WARM_CHAIN, str(FMU_PATH)], capture_output=True,
                          text=True, env=dict(os.environ, **env), timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip().splitlines()


def test_the_warm_newton_in_one_c_call_gives_the_python_loops_bits(tmp_path):
    """Warm starts along an Omega line at A = 40 (large, slow cycles), an A line at
    Omega = 0.5 and tiny amplitudes (a multiplier near 1: the finite-difference Newton):
    every field of every cycle (fixed point, residual, iterations, periods, monodromy,
    measures but C_u and C_w, which agree to the FFTs' rounding) is the same from the kernel's
    warm Newton and from the Python loop."""
    kernel_lines = _warm_chain()
    python_lines = _warm_chain(SLEIGH_SHOOTING_LIB=str(tmp_path / "no_kernel.so"))
    kernel, python = kernel_lines[0::2], python_lines[0::2]
    assert len(kernel) == 20 and kernel == python
    for mine, other in zip(kernel_lines[1::2], python_lines[1::2]):  # C_u, C_w: to rounding
        _assert_same_but_fft(dict(zip(("u0", "C_u", "C_w"), map(float, mine.split()))),
                             dict(zip(("u0", "C_u", "C_w"), map(float, other.split()))))
    assert all("converged=True" in line for line in kernel)
    # the warm path did the work (no fall-back to the transient from rest: <= 8 periods)
    periods = [int(line.split("periods=")[1].split(",")[0]) for line in kernel]
    assert max(periods[1:8] + periods[9:16]) <= 8, periods


@pytest.mark.parametrize("amplitude, forcing_frequency", [(40.0, 2.5), (16.0, 0.5)])
def test_warm_cycles_match_scipy(plant, amplitude, forcing_frequency):
    """A warm start from a neighbour's cycle (the kernel's warm Newton) reaches the cycle an
    independent scipy DOP853 shooting finds, to 1e-6 relative."""
    step = (0.0, 0.5) if amplitude == 40.0 else (2.0, 0.0)
    neighbour = find_limit_cycle(amplitude - step[0], forcing_frequency - step[1], plant=plant,
                                 with_hb_error=False)
    cycle = find_limit_cycle(amplitude, forcing_frequency, plant=plant, with_hb_error=False,
                             guess=neighbour)
    assert cycle.converged and cycle.residual <= 1e-10 and cycle.periods <= 8
    reference = scipy_limit_cycle(amplitude, forcing_frequency)
    for key in ("u0", "vnet", "vnet_signed"):
        assert getattr(cycle, key) == pytest.approx(reference[key], rel=1e-6), key
    assert cycle.initial_state == pytest.approx(reference["initial_state"], rel=1e-6)


def test_a_warm_guess_the_fmu_fails_on_falls_back_and_bad_arguments_are_refused(plant):
    from dataclasses import replace

    kernel = shooting_kernel(plant)
    good = find_limit_cycle(2.0, 1.0, plant=plant, with_hb_error=False)
    from harness.analysis.limit_cycle import _PeriodMap, _warm_settings
    period_map = _PeriodMap(plant, 2.0, 1.0)
    settings = _warm_settings(period_map, 1e-10)
    result = kernel.warm_newton(period_map._template, period_map.period, np.array([1e300, 1e300]),
                                settings)
    assert not result.reached_tol and result.iterations == 0 and result.periods == 1
    assert math.isnan(result.image[0]) and math.isinf(result.residual)
    with pytest.raises(PlantError, match="refused the warm Newton"):
        kernel.warm_newton(period_map._template, math.nan, np.array(good.initial_state),
                           settings)
    # a guess the FMU fails on: the warm attempt's period, then the path from rest
    bad = replace(good, initial_state=(1e300, 1e300))
    cycle = find_limit_cycle(2.0, 1.0, plant=plant, with_hb_error=False, guess=bad)
    assert cycle.converged and cycle.u0 == pytest.approx(good.u0, rel=1e-9)
    assert cycle.periods == good.periods + 1


def _signal_rows(n: int, u, w) -> np.ndarray:
    t = np.arange(n + 1) * (2.0 * math.pi / n)
    rows = np.zeros((n + 1, 7))
    rows[:, 0], rows[:, 1] = u(t), w(t)
    rows[:, 2] = 0.3 * t + 0.1 * np.sin(t)  # theta, x, y: a drift and a loop
    rows[:, 3], rows[:, 4] = np.sin(2 * t) + 0.5 * t, 1.0 - np.cos(t)
    return rows


def _exact_half_peak(signal) -> float:
    """(max - min) / 2 of a smooth 2 pi-periodic signal: a dense scan, each extremum then
    polished by a bounded scalar minimisation (independent of any FFT)."""
    from scipy.optimize import minimize_scalar

    t = np.linspace(0.0, 2.0 * math.pi, 20001)
    values = signal(t)
    extrema = []
    for sign, k in ((-1.0, int(np.argmax(values))), (1.0, int(np.argmin(values)))):
        found = minimize_scalar(lambda s: sign * signal(np.array([s]))[0],
                                bounds=(t[max(k - 1, 0)], t[min(k + 1, t.size - 1)]),
                                method="bounded", options={"xatol": 1e-13})
        extrema.append(sign * found.fun)
    return 0.5 * (extrema[0] - extrema[1])


def test_the_kernels_measures_are_the_exact_extrema_and_numpys_means(plant):
    """sleigh_cycle_measures on known signals: C_u, C_w their exact half peak-to-peak (a
    resolved trigonometric polynomial; a constant: 0), within the FFTs' rounding of numpy's
    interpolant, the same bits as numpy on unresolved samples; u_0, the mean heading and the
    displacements numpy's bits; and no measure where n is not a power of two."""
    from harness.analysis import limit_cycle as lc
    from harness.native.shooting import CYCLE_MEASURES, cycle_measures

    library = shooting_kernel(plant)._library
    u = lambda t: 1.3 + 0.4 * np.sin(t + 0.3) + 0.05 * np.cos(3 * t - 1.0) + 0.01 * np.sin(7 * t)
    w = lambda t: 0.8 * np.cos(t) - 0.2 * np.sin(2 * t + 0.5)
    noisy = np.random.default_rng(3).normal(size=257)
    cases = [(u, w, "resolved"), (w, lambda t: np.full_like(t, 0.25), "constant w"),
             (lambda t: u(t) + 1e-3 * noisy, w, "unresolved u")]
    for first, second, label in cases:
        rows = _signal_rows(256, first, second)
        ours = dict(zip(CYCLE_MEASURES, cycle_measures(library, rows, lc.INTERPOLATION_FACTOR,
                                                       lc.RESOLVED_SPECTRUM_FRACTION)))
        samples = lc.CycleSamples(t=rows[:, 0] * 0, u=rows[:, 0], w=rows[:, 1], theta=rows[:, 2],
                                  x=rows[:, 3], y=rows[:, 4])
        numpy_ = lc._measure(samples, 1.0)
        for name in ("u0", "mean_heading", "displacement_x", "displacement_y", "heading_change"):
            assert ours[name] == getattr(numpy_, name), (label, name)
        for name, signal in (("C_u", first), ("C_w", second)):
            scale = float(np.max(np.abs(rows[:, 0 if name == "C_u" else 1])))
            assert abs(ours[name] - getattr(numpy_, name)) <= FFT_AGREEMENT * scale, (label, name)
            if label == "unresolved u" and name == "C_u":
                assert ours[name] == numpy_.C_u  # the raw samples' extrema: the same steps
            elif label == "constant w" and name == "C_w":
                assert ours[name] == 0.0
            else:  # the interpolant's extrema (16 x denser + a parabolic vertex: that
                # method's own error, measured 2.6e-10 here) are the exact ones
                assert ours[name] == pytest.approx(_exact_half_peak(signal), rel=1e-9), (label, name)
    assert cycle_measures(library, _signal_rows(200, u, w), 16, 1e-9) is None
    assert cycle_measures(library, _signal_rows(256, u, w), 12, 1e-9) is None
    nan_rows = _signal_rows(256, u, w)
    nan_rows[5, 0] = math.nan
    assert np.all(np.isnan(cycle_measures(library, nan_rows, 16, 1e-9)))
