"""Three masters for an SSP system of FMI 2.0 co-simulation FMUs, and the turn's metrics.

* :func:`run_harness`: the harness's own master: an :class:`~harness.system.slave.Fmi2Slave`
  per component (loaded and initialised here, stop time the grid's last point), stepped by
  the native master in C (:func:`harness.native.master.run_master`, one call per run).
  Two exchange orders:

  - ``gauss-seidel`` (default): at each communication point ``t_k`` the inputs are set
    component by component in an order where every source is up to date (here: the
    controller's ``theta, omega`` from the plant's outputs at ``t_k``, then the plant's
    ``tau`` from the controller's output at ``t_k``, which has direct feedthrough), then
    every component steps ``[t_k, t_k+1]``.  With ``derivatives=True`` the controller's
    output derivatives (``fmi2GetRealOutputDerivatives``, orders 1 and 2) are handed to
    the plant (``fmi2SetRealInputDerivatives``): the same arithmetic as ``sleigh turn``.
    The grid is the turn's (``communication_grid`` with the reference's kinks
    ``turn_time`` and ``turn_time + T`` inserted).
  - ``jacobi`` (libcosim's and fmpy's): every component steps with the inputs set from the
    outputs read at the end of the previous step, then all outputs are read and
    transferred (a step-delayed exchange with zero-order hold).  Fixed step, no kinks
    inserted, no derivatives (as libcosim).

* :func:`run_libcosim`: OSP libcosim (libcosimpy) from the archive alone
  (``CosimExecution.from_ssp_file``), a time-series observer on the recorded outputs, in a
  child process (:mod:`harness.system.cosim_child`: libcosim aborts on an initialisation
  error and does not return to Python for signals during its C calls).
* :func:`run_fmpy`: ``fmpy.ssp.simulation.simulate_ssp``.  It runs the archive, but it
  ignores the SSD's ParameterBindings (it applies only its ``parameter_set`` argument), so
  the bindings it parsed itself (``read_ssd``) are passed back to it; it keeps time as a
  running sum ``t += h`` and labels each row with the step's start time although the
  values are those at its end (both handled here).

Every master first calls :func:`load_system`: the archive checked (names, symlinks, sizes),
the experiment's times finite and increasing, the bindings checked against the FMUs' model
descriptions (32-bit integers, declared min/max), the step within ``MAX_LOOP_STEPS``.
Every master returns a :class:`SystemRun` sampled at the communication points.

Why this module is long: the three masters share the run record, the checks of the
archive and the recorded signal list; splitting them would scatter one comparison over
several modules.
"""
from __future__ import annotations

import math
import os
import pickle
import shutil
import signal
import subprocess
import sys
import tempfile
import time as clock
from contextlib import contextmanager
from ctypes import c_double, c_int
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..errors import SspError
from ..fmu.archive import safe_extract, unpack_fmu
from ..fmu.plant import temporary_folder
from ..simulation.grid import communication_grid
from ..simulation.metrics import run_metrics
from ..simulation.turn import LAW_INTEGRAL
from .slave import Fmi2Slave, Fmi3Slave, open_slave
from .ssp import INT32_MAX, INT32_MIN, SystemDescription, read_ssp

__all__ = ["SystemRun", "run_harness", "run_libcosim", "run_fmpy", "turn_metrics",
           "system_metrics",
           "LibcosimUnavailable",
           "load_system", "check_bindings", "run_libcosim_here",
           "MASTERS", "EXCHANGE_ORDERS", "RECORDED"]

MASTERS = ("harness", "libcosim", "fmpy")
EXCHANGE_ORDERS = ("gauss-seidel", "jacobi")
NS = 1_000_000_000
#: (component, variable) recorded at every communication point.
RECORDED = (("plant", "theta"), ("plant", "omega"), ("plant", "u"), ("plant", "x"),
            ("plant", "y"), ("plant", "phi_dot"), ("controller", "tau"), ("controller", "theta_mean"),
            ("controller", "heading_torque"), ("controller", "x_mean"), ("controller", "y_mean"))
#: The Integer outputs recorded where a master can (the harness master, libcosim), as floats.
RECORDED_INTEGERS = (("controller", "waypoints_reached"),)


@dataclass(frozen=True, eq=False)
class SystemRun:
    """A system run: ``time`` [s] (n,), ``signals`` ``"component.variable"`` -> (n,),
    which master and exchange order, whether derivatives were passed, and the wall time of
    the stepping loop [s] over ``steps`` communication steps."""

    time: NDArray[np.float64]
    signals: Mapping[str, NDArray[np.float64]]
    master: str
    exchange: str
    derivatives: bool
    seconds: float
    steps: int
    parameters: Mapping[str, Mapping[str, float | int]] = field(default_factory=dict)
    name: str = ""

    @property
    def seconds_per_step(self) -> float:
        return self.seconds / max(self.steps, 1)


def _period(system: SystemDescription) -> float:
    frequency = float(system.component("controller").parameters.get(
        "forcing_frequency", defaults.FORCING_FREQUENCY))
    return 2.0 * math.pi / frequency


def _scratch() -> str:
    """A temporary folder of a system run (``sleigh-system-PID-XXXX``)."""
    return temporary_folder("sleigh-system-")


def _extract(ssp_path: Path, system: SystemDescription, into: str) -> dict[str, Path]:
    safe_extract(ssp_path, into, SspError, members=[c.source for c in system.components])
    return {c.name: Path(into) / c.source for c in system.components}


def _declared(variable, bound: str):
    value = getattr(variable, bound, None)
    if value is None and getattr(variable, "declaredType", None) is not None:
        value = getattr(variable.declaredType, bound, None)
    return value


#: FMI 3.0 types checked as the FMI 2.0 ones (the 32-bit range of Int32, the Real rules).
_FMI3_KINDS = {"Float64": "Real", "Float32": "Real", "Int32": "Integer"}


def _array_element(variables: Mapping[str, Any], name: str):
    """The FMI 3.0 array variable of a binding ``base[k]`` whose 1-based ``k`` is within its
    one dimension (the FMI 2.0 controller's scalar names bind an FMI 3.0 array's elements),
    else None."""
    base, bracket, rest = name.partition("[")
    array = variables.get(base) if bracket else None
    if array is None or len(array.dimensions) != 1 or array.dimensions[0].start is None:
        return None
    index = rest[:-1] if rest.endswith("]") else ""
    return array if index.isdigit() and 1 <= int(index) <= int(array.dimensions[0].start) else None


def check_bindings(ssp_path: Path, system: SystemDescription) -> None:
    """Refuse a binding that names no variable of its component's FMU, has another type,
    or lies outside the 32-bit range (Integer, Enumeration) or the variable's declared
    ``min``/``max``, before any master hands it to an FMU (one line naming the binding and
    the archive)."""
    import zipfile

    from fmpy import read_model_description

    for component in system.components:
        if not component.parameters:
            continue
        try:
            with zipfile.ZipFile(ssp_path) as archive, archive.open(component.source) as fmu:
                description = read_model_description(fmu)
        except Exception as exc:  # fmpy raises bare Exceptions on bad archives and XML
            detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise SspError(f"{ssp_path}: component {component.name!r}: cannot read the model "
                           f"description of {component.source}: {detail}") from None
        variables = {v.name: v for v in description.modelVariables}
        for name, value in component.parameters.items():
            where = f"{ssp_path}: binding {component.name}.{name} = {value!r}"
            variable = variables.get(name) or _array_element(variables, name)
            if variable is None:
                raise SspError(f"{where}: {component.source} has no variable {name!r}")
            kind = _FMI3_KINDS.get(variable.type, variable.type)
            if kind == "Boolean":
                if not isinstance(value, bool):
                    raise SspError(f"{where}: the variable is Boolean")
                continue
            if isinstance(value, bool) or (kind in ("Integer", "Enumeration")
                                           and not isinstance(value, int)):
                raise SspError(f"{where}: the variable is {kind}")
            if kind in ("Integer", "Enumeration"):
                if not INT32_MIN <= value <= INT32_MAX:
                    raise SspError(f"{where}: outside the 32-bit range of an FMI {kind}")
                number: float = value
            elif kind == "Real":
                number = float(value)
                if math.isnan(number):
                    raise SspError(f"{where}: not a number")
            else:
                continue
            low, high = _declared(variable, "min"), _declared(variable, "max")
            if low is not None and number < float(low):
                raise SspError(f"{where}: below the declared min {low} of {component.source}")
            if high is not None and number > float(high):
                raise SspError(f"{where}: above the declared max {high} of {component.source}")


def check_component_libraries(ssp_path: Path, system: SystemDescription) -> None:
    """Unpack each component's FMU into a scratch folder and check the shared library a
    master would load (:func:`~harness.fmu.archive.unpack_fmu`), so that a truncated one is
    one line for every master -- fmpy and libcosim unpack the archive themselves, and a
    truncated library is a SIGBUS inside ``dlopen``."""
    from fmpy import read_model_description

    scratch = Path(_scratch())
    try:
        for index, component in enumerate(system.components):
            safe_extract(ssp_path, scratch, SspError, members=[component.source])
            inner = scratch / component.source
            try:
                description = read_model_description(str(inner))
            except Exception as exc:  # fmpy raises bare Exceptions on bad archives and XML
                detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise SspError(f"{ssp_path}: component {component.name!r}: cannot read the "
                               f"model description of {component.source}: {detail}") from None
            if description.coSimulation is None:
                continue  # refused by the masters with their own message
            unpack_fmu(inner, scratch / f"unpacked-{index}", description, SspError,
                       description.fmiVersion, f"{ssp_path} ({component.source})")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def load_system(ssp_path: str | Path, step: float | None) -> tuple[SystemDescription, float]:
    """The checked system and communication step [s] every master runs: the archive read
    (:func:`read_ssp`: names, sizes, times), the bindings checked against the FMUs
    (:func:`check_bindings`), each component's shared library (:func:`check_component_libraries`),
    the turn's forcing frequency > 0 (its metrics average over a
    forcing period), and the step finite, > 0 and within ``MAX_LOOP_STEPS`` of the
    experiment's duration."""
    ssp_path = Path(ssp_path)
    system = read_ssp(ssp_path)
    check_bindings(ssp_path, system)
    check_component_libraries(ssp_path, system)
    controller = next((c for c in system.components if c.name == "controller"), None)
    if controller is not None and "forcing_frequency" in controller.parameters:
        frequency = controller.parameters["forcing_frequency"]
        if not float(frequency) > 0.0 or not math.isfinite(float(frequency)):
            raise SspError(f"{ssp_path}: binding controller.forcing_frequency = {frequency!r}: "
                           "the turn needs a finite forcing frequency > 0 rad/s (its metrics "
                           "average over the forcing period)")
    step = step if step is not None else (system.step or defaults.COMMUNICATION_STEP)
    try:
        step = float(step)
    except (TypeError, ValueError):
        raise SspError(f"the communication step must be a number, got {step!r}") from None
    if not (math.isfinite(step) and step > 0.0):
        raise SspError(f"the communication step must be finite and > 0 s, got {step!r}")
    duration = system.stop_time - system.start_time
    steps = duration / step
    if not steps <= defaults.MAX_LOOP_STEPS:
        raise SspError(f"{ssp_path}: {duration!r} s in steps of {step!r} s is {steps:.3g} "
                       f"steps, more than the cap {defaults.MAX_LOOP_STEPS}")
    return system, step


def gauss_seidel_grid(system: SystemDescription, step: float) -> NDArray[np.float64]:
    """The grid [s] the controller's output derivatives assume (its law's kinks inserted):
    the turn's ``turn_grid`` for the turn, a scenario's grid for an archive ``sleigh run
    --ssp`` wrote."""
    from ..control.core import assumed_breakpoints

    duration = system.stop_time - system.start_time
    controller = system.component("controller").parameters
    return system.start_time + communication_grid(
        duration, step, breakpoints=assumed_breakpoints(controller, duration))


def run_harness(ssp_path: str | Path, *, step: float | None = None, derivatives: bool = True,
                exchange: str = "gauss-seidel") -> SystemRun:
    """Run the archive with the harness's master (see the module docstring)."""
    if exchange not in EXCHANGE_ORDERS:
        raise SspError(f"exchange must be one of {', '.join(EXCHANGE_ORDERS)}, got {exchange!r}")
    ssp_path = Path(ssp_path)
    system, step = load_system(ssp_path, step)
    duration = system.stop_time - system.start_time
    if exchange == "gauss-seidel":
        grid = gauss_seidel_grid(system, step)
    else:
        grid = system.start_time + communication_grid(duration, step)
        derivatives = False
    directory = _scratch()
    slaves: dict[str, Fmi2Slave | Fmi3Slave] = {}
    try:
        paths = _extract(ssp_path, system, directory)
        for component in system.components:
            slaves[component.name] = open_slave(paths[component.name], component.name)
        for component in system.components:
            values = dict(component.parameters)
            if "communication_step" in values:  # the controller's derivatives assume the grid
                values["communication_step"] = step
            slaves[component.name].initialize(float(grid[0]), float(grid[-1]), values)
        return _master_run(system, slaves, grid, derivatives, exchange)
    finally:
        for slave in slaves.values():
            slave.close()
        shutil.rmtree(directory, ignore_errors=True)


def _master_run(system: SystemDescription, slaves: Mapping[str, Fmi2Slave | Fmi3Slave],
                grid: NDArray[np.float64], derivatives: bool, exchange: str) -> SystemRun:
    """The native master (:func:`harness.native.master.run_master`) over the slaves."""
    from ..native.master import MasterConnection, MasterFailure, MasterInstance, fmi2_api, \
        fmi3_api, run_master

    names = list(slaves)
    index = {name: i for i, name in enumerate(names)}
    recorded = {c: [v for cc, v in RECORDED if cc == c and v in slaves[c].vr] for c in names}
    integers = {c: [v for cc, v in RECORDED_INTEGERS if cc == c and v in slaves[c].vr]
                for c in names}
    apis = {c: (fmi2_api if slaves[c].fmi_version == "2.0" else fmi3_api)(slaves[c].fmu.dll)
            for c in names}
    instances = [MasterInstance(apis[c], slaves[c].fmu.component,
                                [slaves[c].vr[v] for v in recorded[c]],
                                [slaves[c].vr[v] for v in integers[c]]) for c in names]
    connections, derivative_inputs = [], []
    for link in system.connections:
        source, target = slaves[link.start_element], slaves[link.end_element]
        source_vr = source.vrs([link.start_connector])[0]
        target_vr = target.vrs([link.end_connector])[0]
        passed = (derivatives and source.max_output_derivative_order >= 2
                  and target.can_interpolate_inputs)
        connections.append(MasterConnection(index[link.start_element], source_vr,
                                            index[link.end_element], target_vr,
                                            source.has_feedthrough(link.start_connector), passed))
        derivative_inputs.append(f"{link.end_element}.{link.end_connector}" if passed else None)
    start = clock.perf_counter()
    try:
        run = run_master(instances, connections, grid, exchange=exchange)
    except MasterFailure as failure:
        if failure.status < 0:
            raise SspError(f"{failure}") from None
        slave = slaves[names[failure.instance]]
        raise slave._fail(f"{failure.call}(t = {failure.time!r}, point {failure.point})") from None
    seconds = clock.perf_counter() - start
    signals = {}
    for i, c in enumerate(names):
        for j, v in enumerate(recorded[c]):
            signals[f"{c}.{v}"] = run.records[i][:, j].copy()
        for j, v in enumerate(integers[c]):
            signals[f"{c}.{v}"] = run.integer_records[i][:, j].astype(float)
    for j, name in enumerate(derivative_inputs):
        if name is not None:   # what the target was handed: tau's rate and acceleration
            signals[f"{name}_rate"] = run.derivatives[:, j, 0].copy()
            signals[f"{name}_accel"] = run.derivatives[:, j, 1].copy()
    return SystemRun(grid.copy(), signals, "harness", exchange,
                     any(n is not None for n in derivative_inputs), seconds, len(grid) - 1,
                     {c.name: dict(c.parameters) for c in system.components}, system.name)


class LibcosimUnavailable(SspError):
    """libcosimpy is not installed or cannot be imported (``sleigh system --master all``
    skips libcosim with a note)."""


def refuse_fmi3_components(ssp_path: Path, system: SystemDescription, master: str) -> None:
    """One line, before ``master`` (libcosim, fmpy: FMI 2.0 only here) is handed an archive
    with FMI 3.0 components (their own errors name a path or a missing library)."""
    import zipfile

    from fmpy import read_model_description

    newer = []
    with zipfile.ZipFile(ssp_path) as archive:
        for component in system.components:
            with archive.open(component.source) as fmu:
                if read_model_description(fmu).fmiVersion.startswith("3."):
                    newer.append(component.name)
    if newer:
        raise SspError(f"{ssp_path}: {master} runs FMI 2.0 components only, and "
                       f"{', '.join(newer)} {'is' if len(newer) == 1 else 'are'} FMI 3.0; "
                       "use --master harness")


def run_libcosim(ssp_path: str | Path, *, step: float | None = None) -> SystemRun:
    """Run the archive with OSP libcosim from the SSP alone (fixed step, its own exchange).

    libcosim runs in a child process (``python -m harness.system.cosim_child``): its
    uncaught C++ exceptions abort (SIGABRT) and its C calls do not return to Python for
    signals, so the parent waits for the child, turns its death into one line, and kills
    it on SIGINT/SIGTERM (the CLI then exits 130/143).  Its temporary files (the child's
    TMPDIR) are removed with it."""
    import importlib.util

    ssp_path = Path(ssp_path)
    system, step = load_system(ssp_path, step)
    _libcosim_steps(system, step)
    refuse_fmi3_components(ssp_path, system, "libcosim")
    if importlib.util.find_spec("libcosimpy") is None:
        raise LibcosimUnavailable("libcosim is not installed (pip install libcosimpy)")
    directory = Path(_scratch())
    try:
        result, log = directory / "run.pickle", directory / "libcosim.log"
        package_root = str(Path(__file__).resolve().parents[2])
        env = {**os.environ, "TMPDIR": str(directory),
               "PYTHONPATH": os.pathsep.join(
                   [package_root] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH")
                                     else []))}
        with open(log, "wb") as output:
            process = subprocess.Popen(
                [sys.executable, "-m", "harness.system.cosim_child", str(ssp_path.resolve()),
                 repr(step), str(result)], stdin=subprocess.DEVNULL, stdout=output,
                stderr=output, env=env)
        try:
            status = process.wait()
        finally:
            if process.poll() is None:  # a signal (KeyboardInterrupt, Terminated) came
                process.kill()
                process.wait()
        if status == 0 and result.is_file():
            with open(result, "rb") as stream:
                outcome, value = pickle.load(stream)
            if outcome == "run":
                return value
            if outcome == "unavailable":
                raise LibcosimUnavailable(value)
            raise SspError(value)
        raise SspError(f"libcosim failed on {ssp_path}: {_crash_detail(log, status)}")
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def _crash_detail(log: Path, status: int) -> str:
    """One line from a dead libcosim child: the C++ exception's ``what()``, else its last
    line, and how the process ended."""
    try:
        with open(log, "rb") as stream:
            stream.seek(max(0, os.path.getsize(log) - 65536))
            lines = [line.strip() for line in stream.read().decode("utf-8", "replace")
                     .splitlines() if line.strip()]
    except OSError:
        lines = []
    what = [line.split("what():", 1)[1].strip() for line in lines if "what():" in line]
    detail = what[-1] if what else (lines[-1] if lines else "no message")
    if status < 0:
        try:
            ended = signal.Signals(-status).name
        except ValueError:
            ended = f"signal {-status}"
        return f"{detail} (the libcosim process was killed by {ended})"
    return f"{detail} (the libcosim process exited with status {status})"


def _libcosim_steps(system: SystemDescription, step: float) -> tuple[int, int]:
    """(step [ns], steps) of a libcosim run; the step must be whole nanoseconds."""
    step_ns = round(step * NS)
    if step_ns <= 0 or abs(step_ns - step * NS) > 1e-6 * step * NS:
        raise SspError(f"libcosim needs a step of whole nanoseconds, got {step!r} s")
    return step_ns, int(round((system.stop_time - system.start_time) / step))


def run_libcosim_here(ssp_path: str | Path, step: float) -> SystemRun:
    """:func:`run_libcosim`'s work, in this process (the child's; an error in libcosim's
    initialisation aborts the process)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    ssp_path = Path(ssp_path)
    system = read_ssp(ssp_path)
    step_ns, steps = _libcosim_steps(system, step)
    log_output_level(CosimLogLevel.FATAL)  # its own errors become the one-line SspError
    try:
        execution = CosimExecution.from_ssp_file(str(ssp_path), step_size=step_ns)
    except Exception as exc:  # libcosimpy raises a bare Exception with libcosim's message
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SspError(f"libcosim could not load {ssp_path}: {detail}") from None
    if execution is None or execution.num_slaves() != len(system.components):
        raise SspError(f"libcosim could not load {ssp_path}")
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    indices = {c.name: execution.slave_index_from_instance_name(c.name) for c in system.components}
    references: dict[tuple[str, str], int] = {}
    for component in system.components:
        for variable in execution.slave_variables(indices[component.name]):
            references[(component.name, variable.name.decode())] = variable.reference
    from libcosimpy.CosimEnums import CosimVariableType

    recorded = [(key, False) for key in RECORDED if key in references]
    recorded += [(key, True) for key in RECORDED_INTEGERS if key in references]
    for key, integer in recorded:
        observer.start_time_series(indices[key[0]], value_reference=references[key],
                                   variable_type=(CosimVariableType.INTEGER if integer
                                                  else CosimVariableType.REAL))
    start = clock.perf_counter()
    if not execution.step(steps):
        raise SspError("libcosim failed to step the system")
    seconds = clock.perf_counter() - start
    signals = {}
    times = None
    for key, integer in recorded:
        sample_times, numbers, values = _libcosim_samples(observer, indices[key[0]],
                                                          references[key], steps + 1, integer)
        if list(numbers) != list(range(steps + 1)):
            raise SspError(f"libcosim recorded steps {numbers[:3]}...{numbers[-3:]} of "
                               f"{key[0]}.{key[1]}, not 0..{steps}")
        signals[f"{key[0]}.{key[1]}"] = values
        times = sample_times / NS + system.start_time
    return SystemRun(times, signals, "libcosim", "jacobi", False, seconds, steps,
                     {c.name: dict(c.parameters) for c in system.components}, system.name)


def _libcosim_samples(observer, slave_index: int, reference: int, count: int,
                      integer: bool = False):
    """(time points [ns], step numbers, values as floats) of a Real (or ``integer``: an
    Integer) time series from step 0.

    libcosimpy 0.0.6's ``time_series_real_samples`` trims its lists by the number of step
    numbers equal to 0, which drops a sample whenever step 0 is among them, so the C
    function is called directly."""
    from ctypes import POINTER, c_int64, c_size_t, c_uint32

    from libcosimpy._internal import libcosimc, wrap_function
    from libcosimpy.CosimObserver import CosimObserver

    times = (c_int64 * count)()
    numbers = (c_int64 * count)()
    values = ((c_int if integer else c_double) * count)()
    kind = "integer" if integer else "real"
    function = wrap_function(lib=libcosimc(), funcname=f"cosim_observer_slave_get_{kind}_samples",
                             argtypes=[POINTER(CosimObserver), c_int, c_uint32, c_int64, c_size_t,
                                       type(values), c_int64 * count, c_int64 * count],
                             restype=c_int64)
    got = function(observer._CosimObserver__ptr, slave_index, reference, 0, count, values,
                   numbers, times)
    if got < 0:
        raise SspError("libcosim: cannot read the recorded time series")
    return (np.asarray(times[:got], dtype=float), list(numbers[:got]),
            np.asarray(values[:got], dtype=float))


@contextmanager
def _temporary_files_in(directory: str):
    """Point ``tempfile``'s default folder at ``directory`` for the block, then remove the
    folder: fmpy's ``simulate_ssp`` unpacks the archive and every FMU into folders of its
    own (``mkdtemp()``) and removes them only when the run succeeds."""
    previous = tempfile.tempdir
    tempfile.tempdir = directory
    try:
        yield
    finally:
        tempfile.tempdir = previous
        shutil.rmtree(directory, ignore_errors=True)


def run_fmpy(ssp_path: str | Path, *, step: float | None = None) -> SystemRun:
    """Run the archive with ``fmpy.ssp.simulation.simulate_ssp`` (see the module docstring)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import ParameterSet, find_components, read_ssd

    ssp_path = Path(ssp_path)
    system, step = load_system(ssp_path, step)
    refuse_fmi3_components(ssp_path, system, "fmpy's simulate_ssp")
    try:
        ssd = read_ssd(str(ssp_path))
    except Exception as exc:
        raise SspError(f"fmpy cannot read {ssp_path}: {exc}") from None
    parameters = ParameterSet(name="bindings")
    for component in find_components(ssd.system):
        for binding in component.parameterBindings:
            for values in binding.parameterValues:
                for parameter in values.parameters:
                    parameter.name = f"{component.name}.{parameter.name}"
                    parameters.parameters.append(parameter)
    start = clock.perf_counter()
    try:
        with _temporary_files_in(_scratch()):
            result = simulate_ssp(str(ssp_path), start_time=system.start_time,
                                  stop_time=system.stop_time, step_size=step,
                                  parameter_set=parameters)
    except Exception as exc:  # fmpy raises its own exceptions (FMICallException, OSError, ...)
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SspError(f"fmpy's simulate_ssp failed on {ssp_path}: {detail}") from None
    seconds = clock.perf_counter() - start
    steps = len(result)
    # Row k holds the outputs after the step that started at result['time'][k].
    times = np.concatenate([[system.start_time], np.asarray(result["time"]) + step])
    signals = {}
    for component, variable in RECORDED:
        name = f"{system.name}.{component}.{variable}"
        column = name if name in result.dtype.names else f"{component}.{variable}"
        if column in result.dtype.names:
            initial = 0.0  # fmpy's connectors start at 0 (the turn starts at rest)
            signals[f"{component}.{variable}"] = np.concatenate([[initial], result[column]])
    return SystemRun(times, signals, "fmpy", "jacobi", False, seconds, steps,
                     {c.name: dict(c.parameters) for c in system.components}, system.name)


def system_metrics(run: SystemRun) -> dict[str, Any]:
    """The metric keys of ``sleigh run --json`` of a system run of the sleigh (the plant's
    recorded outputs, the controller's ``tau``, ``theta_mean`` and ``heading_torque``),
    whatever the master, computed by :func:`harness.simulation.metrics.run_metrics`: the
    torque the plant was given is ``controller.tau`` (held over the step; with the harness
    master's derivatives, its Taylor polynomial from ``plant.tau_rate``, ``plant.tau_accel``),
    the reference's last step that of the controller's schedule (``schedule_count`` > 0, an
    archive of ``sleigh run --ssp``) or its ``turn_time``, ``heading_before`` ->
    ``heading_after`` (none with ``law`` 0 or waypoints), the waypoint times from the
    controller's recorded Integer output ``waypoints_reached`` (``[]`` without waypoints, as
    ``sleigh run`` says; null where the master did not record it: fmpy).  ``energy`` is null when
    the master could not record ``plant.phi_dot`` (fmpy records only the SSD's connectors)."""
    controller = run.parameters.get("controller", {})
    plant = run.parameters.get("plant", {})
    s = run.signals
    derivatives = "plant.tau_rate" in s
    signals = {name: s[f"plant.{name}"] for name in ("u", "omega", "theta", "x", "y",
                                                      "phi_dot") if f"plant.{name}" in s}
    signals.update({"theta_mean": s["controller.theta_mean"],
                    "heading_torque": s["controller.heading_torque"],
                    "torque": s["controller.tau"]})
    if derivatives:
        signals["torque_rate"], signals["torque_accel"] = s["plant.tau_rate"], s["plant.tau_accel"]
    law = int(controller.get("law", LAW_INTEGRAL))
    count = int(controller.get("schedule_count", 0))
    waypoint_count = int(controller.get("waypoint_count", 0))
    if law == 0 or waypoint_count > 0:
        last_step = None
    elif count > 0:   # a scenario's reference (sleigh run --ssp)
        from ..control import ReferenceSchedule

        last_step = ReferenceSchedule([
            (float(controller.get(f"schedule_time[{i}]", i - 1)),
             float(controller.get(f"schedule_heading[{i}]", 0.0))) for i in range(1, count + 1)
        ]).last_step()
    else:
        last_step = (float(controller.get("turn_time", defaults.TURN_TIME)),
                     float(controller.get("heading_before", defaults.HEADING_BEFORE)),
                     float(controller.get("heading_after", defaults.HEADING_AFTER)))
    reached: list[float] | None = [] if waypoint_count == 0 else None   # as sleigh run says
    if waypoint_count > 0 and "controller.waypoints_reached" in s:
        from ..native.closed_loop import reached_times

        reached = reached_times(run.time, s["controller.waypoints_reached"])
    amplitude = controller.get("forcing_amplitude")
    return run_metrics(
        run.time, signals, name=run.name,
        amplitude=None if amplitude is None else float(amplitude),
        period=2.0 * math.pi / float(controller.get("forcing_frequency",
                                                    defaults.FORCING_FREQUENCY)),
        wheel_offset=float(plant.get("b", defaults.WHEEL_OFFSET)),
        rotor_inertia=float(plant.get("I_r", defaults.ROTOR_INERTIA)),
        last_step=last_step, waypoint_times=reached, input_derivatives=derivatives)


def turn_metrics(run: SystemRun) -> dict[str, float]:
    """The metrics ``sleigh turn`` prints, from a system run of the turn
    (:func:`system_metrics` under the turn's names, and theta_bar just before the turn)."""
    controller = run.parameters.get("controller", {})
    turn_time = float(controller.get("turn_time", defaults.TURN_TIME))
    metrics = system_metrics(run)
    before_index = int(np.searchsorted(run.time, turn_time - 1e-9 * max(1.0, turn_time)))
    settle = metrics["settling_time"]
    return {
        "heading_before_turn": float(run.signals["controller.theta_mean"][before_index]),
        "heading_final": metrics["heading_final"],
        "settling_time": math.nan if settle is None else settle,
        "vnet": metrics["vnet_final"],
        "peak_integral_torque": metrics["peak_heading_torque"],
    }
