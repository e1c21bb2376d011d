"""The general native master (harness/native/master.c, ``run_master``): N FMI 2.0
instances over a list of connections, Gauss-Seidel or Jacobi.

* every bad argument of the C entry point, through ctypes, is refused with status -1 and a
  message naming it, before any FMI call (the library runs under ASan in
  ./build.sh sanitize, and tests/c/master_driver.c under valgrind);
* the Gauss-Seidel order is the connections' dependency order, not the list's: a shuffled
  list runs bit for bit the same; an algebraic loop through feedthrough is refused;
* two closed loops in one call (four instances) are each their own two-instance run, bit
  for bit;
* the exchange error: Jacobi against Gauss-Seidel with derivatives is O(h) (the
  difference halves with the step); with the input derivatives the plant under the
  controller's feedforward is an independent DOP853 solve of tau = A sin(t) to O(h^3),
  held to O(h);
* ``sleigh system --json`` prints the metric keys of ``sleigh run --json`` for every
  master, from the one metrics function: the harness master equals ``sleigh run
  scenarios/paper-turn.toml`` (another engine), libcosim equals the harness master's
  Jacobi run.
"""
from __future__ import annotations

import json
import math
from ctypes import POINTER, c_double, c_int32, c_uint, pointer

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from harness.fmu.plant import OUTPUT_NAMES, open_plant
from harness.native import master as native
from harness.native.master import (ControllerFmu, MasterConnection, MasterFailure,
                                   MasterInstance, fmi2_api, run_master, run_native)
from harness.simulation.grid import communication_grid, turn_grid
from harness.simulation.metrics import RUN_METRIC_KEYS
from harness.simulation.turn import TurnConfig, controller_values
from harness.system.masters import run_harness
from harness.system.turn import write_turn_ssp
from helpers.native_runs import sleigh
from helpers.paths import CONTROLLER_FMU_PATH, FMU_PATH, ROOT
from helpers.sampled_loop import ALPHA, B, C, M

BAD = -1


def _start(plant, controller, config: TurnConfig, grid) -> None:
    plant.reset(start_time=float(grid[0]))
    controller.initialize(float(grid[0]), controller_values(config, config.resolved_amplitude()),
                          float(grid[-1]))


def _turn_parts(plant, controller):
    """(instances, connections) of the turn, as run_native builds them."""
    instances = [MasterInstance(fmi2_api(plant._fmu.dll), plant._fmu.component,
                                [plant.vr[n] for n in OUTPUT_NAMES]),
                 MasterInstance(controller.api, controller.component,
                                [controller.vr[n] for n in native.CONTROLLER_RECORDED])]
    connections = [MasterConnection(0, plant.vr["theta"], 1, controller.vr["theta"], False),
                   MasterConnection(0, plant.vr["omega"], 1, controller.vr["omega"], False),
                   MasterConnection(1, controller.vr["tau"], 0, plant.vr["tau"], True, True)]
    return instances, connections


def test_bad_arguments_are_refused_by_the_c_entry_point():
    """Each call would read or write out of bounds if it were not refused: status -1, the
    message names the bad value, no FMI call (the plant is never initialised here)."""
    library = native.load_library()
    with open_plant(FMU_PATH) as plant:
        api = fmi2_api(plant._fmu.dll)
        recorded = (c_uint * 2)(plant.vr["theta"], plant.vr["u"])
        rows = np.zeros((3, 2))
        real = POINTER(c_double)
        instances = (native._Instance * 2)(
            native._Instance(pointer(api), plant._fmu.component, recorded, 2,
                             rows.ctypes.data_as(real)),
            native._Instance(pointer(api), plant._fmu.component, recorded, 0, None))
        good = native._Connection(0, 1, plant.vr["theta"], plant.vr["tau"], 0, 0)
        grid = np.array([0.0, 0.1, 0.2])

        def call(instance_count=2, connections=None, connection_count=1, exchange=0,
                 points=grid, count=None, table=instances):
            links = connections if connections is not None else (native._Connection * 1)(good)
            failure = native._Failure()
            status = library.sleigh_master_run(
                table, instance_count, links, connection_count, exchange,
                np.ascontiguousarray(points).ctypes.data_as(real),
                points.size if count is None else count, None, failure)
            return status, failure.message.decode()

        cases = [
            (call(instance_count=0), "instance_count 0"),
            (call(instance_count=65), "instance_count 65"),
            (call(connection_count=4097), "connection_count 4097"),
            (call(exchange=2), "exchange 2"),
            (call(exchange=-1), "exchange -1"),
            (call(count=0), "the grid is empty"),
            (call(count=2**62), "count 4611686018427387904 is too large"),
            (call(points=np.array([0.0, 0.2, 0.1])), "grid[2]"),
            (call(points=np.array([0.0, math.nan])), "grid[1] = nan"),
            (call(points=np.array([0.0, 0.0])), "grid[1]"),
            (call(connections=(native._Connection * 1)(
                native._Connection(0, 2, 0, 0, 0, 0))), "connection 0: instance 0 -> 2"),
            (call(connections=(native._Connection * 1)(
                native._Connection(7, 0, 0, 0, 0, 0))), "connection 0: instance 7 -> 0"),
            (call(connections=(native._Connection * 1)(
                native._Connection(0, 0, 0, 0, 1, 0))), "algebraic loop"),
        ]
        bad_record = (native._Instance * 2)(instances[0], instances[1])
        bad_record[0].record = None
        cases.append((call(table=bad_record), "instance 0: recorded or record is NULL"))
        wide = (native._Instance * 2)(instances[0], instances[1])
        wide[1].recorded_count = 4097
        cases.append((call(table=wide), "instance 1: recorded_count 4097"))
        integer_rows = np.zeros((3, 1), dtype=np.int32)
        integer_recorded = (c_uint * 1)(plant.vr["theta"])
        for field, value, expected in (
                ("recorded_integer_count", 4097, "instance 1: recorded_integer_count 4097"),
                ("integer_record", None, "instance 1: recorded_integers, integer_record or "
                                         "fmi2GetInteger is NULL")):
            table = (native._Instance * 2)(instances[0], instances[1])
            table[1].recorded_integers, table[1].recorded_integer_count = integer_recorded, 1
            table[1].integer_record = integer_rows.ctypes.data_as(POINTER(c_int32))
            setattr(table[1], field, value)
            cases.append((call(table=table), expected))
        without_get_integer = native._Api(2, api.set_real, api.get_real, None, None, api.do_step)
        table = (native._Instance * 2)(instances[0], instances[1])
        table[1].api = pointer(without_get_integer)
        table[1].recorded_integers, table[1].recorded_integer_count = integer_recorded, 1
        table[1].integer_record = integer_rows.ctypes.data_as(POINTER(c_int32))
        cases.append((call(table=table), "fmi2GetInteger is NULL"))
        no_api = (native._Instance * 2)(instances[0], instances[1])
        no_api[1].api = None
        cases.append((call(table=no_api), "instance 1: api is NULL"))
        lacking = native._Api(2, api.set_real, api.get_real, None, None, api.do_step)
        no_derivatives = (native._Instance * 2)(instances[0], instances[1])
        no_derivatives[0].api = pointer(lacking)
        cases.append((call(table=no_derivatives, connections=(native._Connection * 1)(
            native._Connection(0, 1, 0, 0, 0, 1))), "connection 0: derivatives without"))
        for version, expected in ((4, "instance 0: fmi_version 4 is neither 2 nor 3"),
                                  (3, "instance 0: fmi3SetFloat64, fmi3GetFloat64 or "
                                      "fmi3DoStep is NULL")):
            wrong = native._Api(version, api.set_real, api.get_real,
                                api.set_input_derivatives, api.get_output_derivatives,
                                api.do_step)
            table = (native._Instance * 2)(instances[0], instances[1])
            table[0].api = pointer(wrong)
            cases.append((call(table=table), expected))
        fmi3 = native._Api(3, None, None, None, None, None, api.set_real, api.get_real, None,
                           api.do_step)  # never called: refused first
        into_fmi3 = (native._Instance * 2)(instances[0], instances[1])
        into_fmi3[1].api = pointer(fmi3)
        cases.append((call(table=into_fmi3, connections=(native._Connection * 1)(
            native._Connection(0, 1, 0, 0, 0, 1))), "derivatives into FMI 3.0 instance 1"))
        for (status, message), expected in cases:
            assert status == BAD and expected in message, (expected, status, message)
        assert library.sleigh_master_run(instances, 2, None, 0, 0, None, 0, None, None) == BAD
        assert np.all(rows == 0.0)  # nothing was recorded


def test_bad_arguments_from_python_are_one_master_failure():
    with open_plant(FMU_PATH) as plant:
        instance = MasterInstance(fmi2_api(plant._fmu.dll), plant._fmu.component)
        loop = [MasterConnection(0, plant.vr["theta"], 0, plant.vr["tau"], True)]
        with pytest.raises(MasterFailure, match="algebraic loop") as caught:
            run_master([instance], loop, np.array([0.0, 0.1]))
        assert caught.value.status == BAD and caught.value.call == "arguments"
        with pytest.raises(native.NativeMasterError, match="exchange must be one of"):
            run_master([instance], [], np.array([0.0, 0.1]), exchange="sideways")


def test_the_gauss_seidel_order_is_the_dependency_order_not_the_list():
    config = TurnConfig(duration=40.0, turn_time=20.0, fmu_path=FMU_PATH)
    grid = turn_grid(config.duration, config.step, config.turn_time, config.period)
    with open_plant(FMU_PATH) as plant, ControllerFmu(CONTROLLER_FMU_PATH) as controller:
        _start(plant, controller, config, grid)
        rows, controls, _ = run_native(plant, controller, grid, OUTPUT_NAMES)
        instances, connections = _turn_parts(plant, controller)
        _start(plant, controller, config, grid)
        shuffled = run_master(instances, connections[::-1], grid)
        _start(plant, controller, config, grid)
        jacobi = run_master(instances, connections, grid, exchange="jacobi")
    np.testing.assert_array_equal(shuffled.records[0], rows)
    np.testing.assert_array_equal(shuffled.records[1], controls)
    assert np.all(shuffled.derivatives[:, 1:, :] == 0.0)  # only tau (first now) has them
    assert np.any(shuffled.derivatives[:, 0, :] != 0.0)
    # Jacobi: each input a step late, another run
    assert 0.0 < np.max(np.abs(jacobi.records[1][:, 1] - controls[:, 1])) < 1e-2


def test_two_closed_loops_in_one_call_are_each_their_own_run():
    """Four instances, six connections, indices 2 and 3 for the second loop (K_I doubled):
    each loop's rows are bit for bit those of its own two-instance run."""
    configs = (TurnConfig(duration=40.0, turn_time=20.0, fmu_path=FMU_PATH),
               TurnConfig(duration=40.0, turn_time=20.0, ki=0.006, fmu_path=FMU_PATH))
    grid = turn_grid(40.0, configs[0].step, 20.0, configs[0].period)
    with open_plant(FMU_PATH) as plant_a, open_plant(FMU_PATH) as plant_b, \
            ControllerFmu(CONTROLLER_FMU_PATH, "a") as controller_a, \
            ControllerFmu(CONTROLLER_FMU_PATH, "b") as controller_b:
        alone = []
        for plant, controller, config in ((plant_a, controller_a, configs[0]),
                                          (plant_b, controller_b, configs[1])):
            _start(plant, controller, config, grid)
            alone.append(run_native(plant, controller, grid, OUTPUT_NAMES))
        first, links_a = _turn_parts(plant_a, controller_a)
        second, links_b = _turn_parts(plant_b, controller_b)
        moved = [MasterConnection(c.source + 2, c.source_vr, c.target + 2, c.target_vr,
                                  c.feedthrough, c.derivatives) for c in links_b]
        for plant, controller, config in ((plant_a, controller_a, configs[0]),
                                          (plant_b, controller_b, configs[1])):
            _start(plant, controller, config, grid)
        together = run_master(first + second, moved[:1] + links_a + moved[1:], grid)
    for loop in range(2):
        np.testing.assert_array_equal(together.records[2 * loop], alone[loop][0])
        np.testing.assert_array_equal(together.records[2 * loop + 1], alone[loop][1])
    assert not np.array_equal(alone[0][1], alone[1][1])


def _max_theta_mean_difference(a, b) -> float:
    return float(np.max(np.abs(a.signals["controller.theta_mean"]
                               - b.signals["controller.theta_mean"])))


def test_jacobi_against_gauss_seidel_with_derivatives_is_first_order_in_the_step(tmp_path):
    """Jacobi holds every input a step late (tau(t_k) over [t_k+1, t_k+2]): an O(h)
    exchange error; Gauss-Seidel with tau's rate and acceleration extrapolates tau over the
    step it belongs to: O(h^3).  So max |d theta_mean| between them halves with h."""
    differences = []
    for step in (0.05, 0.025):
        config = TurnConfig(step=step, fmu_path=FMU_PATH)
        ssp = write_turn_ssp(tmp_path / f"turn-{step}.ssp", FMU_PATH, CONTROLLER_FMU_PATH, config)
        gauss_seidel = run_harness(ssp, step=step)
        # on Jacobi's grid (no kinks inserted): the points they share
        jacobi = run_harness(ssp, step=step, exchange="jacobi")
        shared = np.isin(gauss_seidel.time, jacobi.time)
        assert np.array_equal(gauss_seidel.time[shared], jacobi.time)
        differences.append(float(np.max(np.abs(
            gauss_seidel.signals["controller.theta_mean"][shared]
            - jacobi.signals["controller.theta_mean"]))))
    ratio = differences[0] / differences[1]
    print(f"max |d theta_mean| Gauss-Seidel+derivatives vs Jacobi: h = 0.05: "
          f"{differences[0]:.3e} rad, h = 0.025: {differences[1]:.3e} rad, ratio {ratio:.3f}")
    assert 1.8 <= ratio <= 2.2


def _open_loop_reference(duration, grid, amplitude):
    """The plant (4)-(8) under tau = A sin(t) from rest, scipy DOP853 (rtol 1e-12), at the
    grid points: u, omega, theta, x, y (the parameters of helpers.sampled_loop)."""
    def rhs(t, s):
        u, w, th = s[0], s[1], s[2]
        tau = amplitude * math.sin(t)
        return [B * w * w - (C / M) * u, (-M * B * u * w + tau) / ALPHA, w,
                u * math.cos(th) - w * B * math.sin(th), u * math.sin(th) + w * B * math.cos(th)]
    solution = solve_ivp(rhs, (0.0, duration), [0.0] * 5, method="DOP853", rtol=1e-12,
                         atol=1e-14, t_eval=grid)
    assert solution.success
    return solution.y.T


def test_input_derivatives_against_an_independent_dop853_solve():
    """The controller's feedforward alone (law 0) through the master: with tau's rate and
    acceleration handed over (Gauss-Seidel, as sleigh turn) the plant's states follow the
    exact A sin(t) of DOP853 to O(h^3) per unit time (error / 8 or better when h halves),
    held (no derivatives) only to O(h) (error / 2)."""
    amplitude, duration = -1.14, 60.0
    errors = {}
    for derivatives in (True, False):
        for step in (0.05, 0.025):
            grid = communication_grid(duration, step)
            config = TurnConfig(duration=duration, turn_time=30.0, step=step, ki=0.0,
                                amplitude=amplitude)
            values = {**controller_values(config, amplitude), "law": 0}
            with open_plant(FMU_PATH) as plant, \
                    ControllerFmu(CONTROLLER_FMU_PATH) as controller:
                plant.reset()
                controller.initialize(0.0, values, duration)
                rows, _, _ = run_native(plant, controller, grid, OUTPUT_NAMES,
                                        derivatives=derivatives)
            columns = [OUTPUT_NAMES.index(n) for n in ("u", "omega", "theta", "x", "y")]
            errors[derivatives, step] = float(np.max(np.abs(
                rows[:, columns] - _open_loop_reference(duration, grid, amplitude))))
    print("max state error against DOP853:", {k: f"{v:.2e}" for k, v in errors.items()})
    assert errors[True, 0.05] < 1e-6 and errors[True, 0.025] < errors[True, 0.05] / 8.0
    assert 1.8 <= errors[False, 0.05] / errors[False, 0.025] <= 2.2
    assert errors[False, 0.05] > 1e-3


def test_sleigh_system_prints_the_sleigh_run_metrics_for_every_master(tmp_path):
    done = sleigh("run", str(ROOT / "scenarios" / "paper-turn.toml"), "--out", str(tmp_path),
                  "--json")
    assert done.returncode == 0, done.stderr
    run = json.loads(done.stdout)
    results = {}
    for master, extra in (("harness", ()), ("harness", ("--exchange", "jacobi")),
                          ("libcosim", ()), ("fmpy", ())):
        done = sleigh("system", "--master", master, *extra, "--json")
        assert done.returncode == 0, done.stderr
        result = json.loads(done.stdout)
        assert tuple(result)[:len(RUN_METRIC_KEYS)] == RUN_METRIC_KEYS
        assert result["waypoint_times"] == [] and result["name"] == "SleighTurn"  # as sleigh run says
        results[(master,) + extra] = result
    harness = results[("harness",)]
    # Gauss-Seidel with derivatives is sleigh run's (Python engine) exchange
    for key in ("amplitude", "heading_final", "settling_time", "overshoot", "vnet_final",
                "peak_heading_torque", "energy"):
        assert abs(harness[key] - run[key]) <= 1e-9 * max(1.0, abs(run[key])), key
    # libcosim is the harness master's Jacobi exchange; fmpy records no phi_dot (no energy)
    jacobi = results[("harness", "--exchange", "jacobi")]
    for other, keys in ((results[("libcosim",)], RUN_METRIC_KEYS[2:]),
                        (results[("fmpy",)], RUN_METRIC_KEYS[2:-2])):
        for key in keys:
            if key == "waypoint_times":
                continue
            assert abs(other[key] - jacobi[key]) <= 1e-9 * max(1.0, abs(jacobi[key])), key
    assert results[("fmpy",)]["energy"] is None


def test_one_stop_time_rule_the_native_turn_and_the_harness_ssp_master(tmp_path):
    """Duration 40.03 s at h = 0.05: the last step is 0.03 s.  The controller's output
    derivatives extrapolate tau over the step it guesses from the grid rule and its stop
    time; both paths set the stop time to the grid's last point, so the rates handed over
    at 40 s, and every recorded signal, are the same bit for bit -- and a controller left
    without that stop time (a step of 0.05 s guessed) hands over other rates."""
    config = TurnConfig(duration=40.03, turn_time=20.0, fmu_path=FMU_PATH)
    grid = turn_grid(config.duration, config.step, config.turn_time, config.period)
    assert grid[-1] - grid[-2] == pytest.approx(0.03)
    ssp = write_turn_ssp(tmp_path / "turn.ssp", FMU_PATH, CONTROLLER_FMU_PATH, config)
    system = run_harness(ssp)
    assert np.array_equal(system.time, grid)
    with open_plant(FMU_PATH) as plant, ControllerFmu(CONTROLLER_FMU_PATH) as controller:
        rates = {}
        for stop in (float(grid[-1]), 1e6):
            plant.reset()
            controller.initialize(0.0, controller_values(config, config.resolved_amplitude()),
                                  stop)
            rows, controls, rates[stop] = run_native(plant, controller, grid, OUTPUT_NAMES)
            if stop == grid[-1]:
                native_theta, native_theta_mean = rows[:, OUTPUT_NAMES.index("theta")], controls[:, 1]
    np.testing.assert_array_equal(system.signals["plant.tau_rate"], rates[grid[-1]][:, 0])
    np.testing.assert_array_equal(system.signals["plant.tau_accel"], rates[grid[-1]][:, 1])
    np.testing.assert_array_equal(system.signals["plant.theta"], native_theta)
    np.testing.assert_array_equal(system.signals["controller.theta_mean"], native_theta_mean)
    np.testing.assert_array_equal(rates[grid[-1]][:-2], rates[1e6][:-2])
    assert abs(rates[grid[-1]][-2, 0] - rates[1e6][-2, 0]) > 1e-8
