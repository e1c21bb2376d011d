"""The native master (issue 13, harness/native/): the turn's closed loop of the plant FMU
and the controller FMU in one C call.

* against the Python controllers (`run_turn(engine="python")`): theta_mean within 1e-12 rad
  over the whole run, the turn's metrics within 1e-9;
* against the harness master of harness/system (the same Gauss-Seidel exchange order, in
  Python) on the turn's SSP archive: every recorded signal within 1e-12;
* failures (the plant's doStep, the controller's doStep, a controller FMU without binaries,
  a missing library) come back as one line, exit 2 from `sleigh turn`, no crash;
* the engine choice: native by default when available, python otherwise, `--engine`.

Under ./build.sh sanitize the library is the ASan/UBSan build (SLEIGH_MASTER_LIB) and the
FMUs are the sanitized ones."""
from __future__ import annotations

import json

import numpy as np
import pytest

from harness.errors import HarnessError, NativeMasterError, PlantError
from harness.fmu.plant import OUTPUT_NAMES, open_plant
from harness.native.master import ControllerFmu, native_available, run_native
from harness.simulation.grid import communication_grid
from harness.simulation.turn import TurnConfig, controller_values, run_turn
from harness.system.masters import RECORDED, run_harness
from harness.system.turn import write_turn_ssp
from helpers import broken_fmus
from helpers.native_runs import both_engines, sleigh
from helpers.paths import CONTROLLER_FMU_PATH, FMU3_PATH, FMU_PATH

METRICS = ("heading_before_turn", "heading_final", "settling_time", "vnet",
           "peak_integral_torque")


@pytest.fixture(scope="module")
def engines():
    return both_engines()


def test_the_native_library_and_the_controller_fmu_are_built():
    assert native_available(), "run ./build.sh: harness/data/sleigh_master.so or the controller"


def test_native_turn_is_the_python_turn(engines):
    """theta_mean within 1e-12 rad at every communication point, metrics within 1e-9."""
    python, native = engines
    assert (python.engine, native.engine) == ("python", "native")
    assert np.array_equal(python.time, native.time)
    difference = float(np.max(np.abs(native.theta_mean - python.theta_mean)))
    print(f"native vs python engine: max |d theta_mean| = {difference:.2e} rad "
          f"over {python.time.size} points")
    assert difference <= 1e-12
    for name in OUTPUT_NAMES:  # the constraint force too: read before tau is set, as in Python
        assert np.max(np.abs(getattr(native, name) - getattr(python, name))) <= 1e-10, name
    assert np.max(np.abs(native.integral_torque - python.integral_torque)) <= 1e-12
    assert np.max(np.abs(native.torque - python.torque)) <= 1e-12
    for key in METRICS:
        a, b = python.summary()[key], native.summary()[key]
        assert abs(a - b) <= 1e-9 * max(1.0, abs(a)), (key, a, b)


@pytest.mark.parametrize("step", [0.05, 0.02])
def test_native_master_is_the_harness_master(tmp_path, step):
    """Same exchange order, call for call: every signal the harness master records agrees
    to 1e-12 (in practice bit for bit)."""
    config = TurnConfig(step=step, fmu_path=FMU_PATH)
    ssp = write_turn_ssp(tmp_path / "turn.ssp", FMU_PATH, CONTROLLER_FMU_PATH, config)
    system = run_harness(ssp, step=step)
    with open_plant(FMU_PATH) as plant, ControllerFmu(CONTROLLER_FMU_PATH) as controller:
        native = run_turn(config, plant=plant, engine="native", controller=controller)
    assert np.max(np.abs(system.time - native.time)) == 0.0
    mapping = {"tau": "torque", "theta_mean": "theta_mean", "heading_torque": "integral_torque"}
    worst = 0.0
    for component, variable in RECORDED:
        if component == "controller" and variable not in mapping:
            continue   # x_mean, y_mean: the turn's run keeps none
        field = variable if component == "plant" else mapping[variable]
        d = float(np.max(np.abs(system.signals[f"{component}.{variable}"]
                                - getattr(native, field))))
        worst = max(worst, d)
        assert d <= 1e-12, (component, variable, d)
    print(f"native vs harness master (h = {step}): largest difference {worst:.2e}")


def test_a_failing_plant_step_is_one_plant_error():
    """K_I = 1e300: the plant's doStep discards at t = 0.05; the loop stops there."""
    config = TurnConfig(ki=1e300, duration=20.0, turn_time=10.0, fmu_path=FMU_PATH)
    with pytest.raises(PlantError) as caught:
        with ControllerFmu(CONTROLLER_FMU_PATH) as controller:
            run_turn(config, engine="native", controller=controller)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith("the native master: plant fmi2DoStep at t = 0.05 (point 1) "
                              "returned Discard: "), message
    assert "derivatives became non-finite" in message
    assert caught.value.function == "fmi2DoStep"


def test_a_failing_controller_step_is_one_native_master_error():
    """The controller started at t = 1 while the grid starts at 0: its first doStep refuses
    (its own message), the plant and the controller are still usable afterwards."""
    config = TurnConfig(duration=20.0, turn_time=10.0)
    grid = communication_grid(config.duration, config.step)
    amplitude = config.resolved_amplitude()
    with open_plant(FMU_PATH) as plant, ControllerFmu(CONTROLLER_FMU_PATH) as controller:
        plant.reset()
        controller.initialize(1.0, controller_values(config, amplitude), float(grid[-1]))
        with pytest.raises(NativeMasterError) as caught:
            run_native(plant, controller, grid, OUTPUT_NAMES)
        message = str(caught.value)
        assert message.startswith("the native master: controller fmi2DoStep at t = 0.0 "
                                  "(point 0) returned Error: "), message
        assert "is not the instance's time" in message and "\n" not in message
        again = run_turn(config, plant=plant, engine="native", controller=controller)
        assert again.engine == "native" and np.isfinite(again.heading_final)


def test_sleigh_turn_plant_failure_is_one_line_exit_2():
    done = sleigh("turn", "--ki", "1e300", "--duration", "20", "--turn-time", "10",
                  "--engine", "native", "--json")
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sleigh turn: error: the native master: "
                                                   "plant fmi2DoStep"), done.stderr


def test_a_controller_fmu_without_binaries_is_one_line_exit_2(tmp_path):
    broken = broken_fmus.no_binaries(CONTROLLER_FMU_PATH, tmp_path)
    done = sleigh("turn", "--duration", "20", "--turn-time", "10", "--json",
                  SLEIGH_CTRL_FMU=str(broken))
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "sleigh turn: error: cannot load the controller FMU"), done.stderr


def test_without_the_library_the_turn_falls_back_to_python(tmp_path):
    missing = str(tmp_path / "no_master.so")
    fallback = sleigh("turn", "--duration", "20", "--turn-time", "10", SLEIGH_MASTER_LIB=missing)
    assert fallback.returncode == 0, fallback.stderr
    assert fallback.stdout.strip().splitlines()[-1].split()[1] == "python"
    forced = sleigh("turn", "--duration", "20", "--turn-time", "10", "--engine", "native",
                    SLEIGH_MASTER_LIB=missing)
    assert forced.returncode == 2
    assert forced.stderr.strip().splitlines() == [
        f"sleigh turn: error: the native master library is missing: {missing} (run ./build.sh)"]


def test_a_library_that_is_not_the_master_is_one_line(tmp_path):
    bogus = tmp_path / "sleigh_master.so"
    bogus.write_bytes(b"not a shared library")
    done = sleigh("turn", "--duration", "20", "--turn-time", "10", SLEIGH_MASTER_LIB=str(bogus))
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot load the native master" in lines[0], done.stderr


def test_the_default_engine_is_native_and_both_print_the_same_keys():
    native = sleigh("turn", "--duration", "20", "--turn-time", "10")
    assert native.returncode == 0, native.stderr
    assert native.stdout.strip().splitlines()[-1].split()[1] == "native"
    a = json.loads(sleigh("turn", "--duration", "20", "--turn-time", "10", "--json").stdout)
    b = json.loads(sleigh("turn", "--duration", "20", "--turn-time", "10", "--json",
                          "--engine", "python").stdout)
    assert list(a) == list(b)
    for key in a:
        if a[key] is None or b[key] is None:  # not settled within 20 s: on both engines
            assert a[key] is None and b[key] is None, key
        else:
            assert abs(a[key] - b[key]) <= 1e-9 * max(1.0, abs(a[key])), key


def test_an_fmi3_plant_runs_on_the_native_master_like_the_python_engine():
    """The native master steps an FMI 3.0 plant (fmi3GetFloat64/SetFloat64/DoStep; tau held
    over each step, FMI 3.0 having no input derivatives, as the Python engine holds it)."""
    config = TurnConfig(duration=40.0, turn_time=20.0, fmu_path=FMU3_PATH)
    native = run_turn(config)
    python = run_turn(config, engine="python")
    assert native.engine == "native" and python.engine == "python"
    assert np.max(np.abs(native.theta_mean - python.theta_mean)) <= 1e-12
    for name in OUTPUT_NAMES:
        assert np.max(np.abs(getattr(native, name) - getattr(python, name))) <= 1e-10, name
    # held tau: another run than the FMI 2.0 plant's Taylor polynomial
    fmi2 = run_turn(TurnConfig(duration=40.0, turn_time=20.0, fmu_path=FMU_PATH))
    assert np.max(np.abs(fmi2.theta - native.theta)) > 1e-6


def test_a_bad_engine_name_is_a_harness_error():
    with pytest.raises(HarnessError, match="engine must be one of native, python"):
        run_turn(TurnConfig(), engine="fortran")
