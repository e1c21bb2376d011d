"""The ctypes binding of the native master (``master.c``) and the controller FMU it steps.

:func:`run_master` co-simulates N initialised FMI 2.0 instances over a list of
connections (Gauss-Seidel or Jacobi, input derivatives where asked) in one C call
(``sleigh_master_run``), the recorded outputs of each instance written into numpy arrays;
it is the loop of ``sleigh turn`` (native engine) and of ``sleigh system --master harness``.
:func:`run_native` is the turn's use of it: the plant (an
:class:`~harness.fmu.plant.Fmi2Plant`, already reset) and a :class:`ControllerFmu`
(already initialised), Gauss-Seidel, the controller's output derivatives of order 1 and 2
handed to the plant, the plant's outputs (:data:`~harness.fmu.plant.OUTPUT_NAMES`) and the
controller's :data:`CONTROLLER_RECORDED` recorded.

The stop-time rule (every path: the native turn, the harness SSP master, the benchmark):
the controller FMU's ``fmi2SetupExperiment`` gets ``stopTimeDefined = true`` and
``stopTime =`` the grid's last point (:meth:`ControllerFmu.initialize` requires it; the
harness SSP master gives it to every component), so its output derivatives, which
extrapolate tau over the coming step and guess that step from the grid rule and the stop
time, see the same shortened last step on every path (a test checks the native turn and
the SSP master agree bit for bit when the duration is not a multiple of the step).  The
plant only checks a stop time, it does not use one; ``Fmi2Plant.reset`` sets none.  The C side is
handed the FMI function pointers of the libraries fmpy loaded and the component pointers,
so nothing is loaded twice.  A failing FMI call stops the loop; it comes back as one
:class:`~harness.errors.PlantError` (plant) or :class:`~harness.errors.NativeMasterError`
(controller) with the call, the time and the FMU's own logged message.

The library is ``$SLEIGH_MASTER_LIB`` or ``harness/data/sleigh_master.so`` (package data);
the controller FMU ``$SLEIGH_CTRL_FMU`` or ``harness/data/SleighController.fmu``.

Why this module is long: it mirrors master.h (the structures, the library's loading and
ABI check), turns a failure into one error, and holds the controller FMU's instance the
native engine steps; split, the ctypes mirror of one header would be spread over modules.
"""
from __future__ import annotations

import os
from ctypes import (POINTER, Structure, c_char, c_double, c_int, c_int32, c_size_t, c_uint,
                    c_void_p, cast, pointer)
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..errors import NativeMasterError, PlantError
from .library import load_checked, packaged_library
from ..fmu.archive import check_archive
from ..fmu.plant import load_unpacked
from ..fmu.release import release_fmi2_instance

__all__ = ["ControllerFmu", "run_native", "run_master", "MasterInstance", "MasterConnection",
           "MasterRun", "MasterFailure", "fmi2_api", "fmi3_api", "native_available",
           "default_library_path", "default_controller_path", "load_library",
           "CONTROLLER_RECORDED", "ABI", "EXCHANGES"]

ABI = 3
MESSAGE_SIZE = 160
EXCHANGES = ("gauss-seidel", "jacobi")
CONTROLLER_RECORDED = ("tau", "theta_mean", "heading_torque")
CALL_NAMES = ("fmi2GetReal", "fmi2SetReal", "fmi2GetRealOutputDerivatives",
              "fmi2SetRealInputDerivatives", "fmi2DoStep", "arguments", "fmi2GetInteger")
STATUS_NAMES = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
FIRST_FAILING_STATUS = 2  # fmi2Discard
_FUNCTIONS = ("fmi2SetReal", "fmi2GetReal", "fmi2SetRealInputDerivatives",
              "fmi2GetRealOutputDerivatives", "fmi2DoStep")


class _Api(Structure):
    """SleighMasterApi: the FMI version and the entry points of one instance."""
    _fields_ = [("fmi_version", c_int), ("set_real", c_void_p), ("get_real", c_void_p),
                ("set_input_derivatives", c_void_p), ("get_output_derivatives", c_void_p),
                ("do_step", c_void_p), ("set_float64", c_void_p), ("get_float64", c_void_p),
                ("get_output_derivatives3", c_void_p), ("do_step3", c_void_p),
                ("get_integer", c_void_p), ("get_int32", c_void_p)]


class _Instance(Structure):
    """SleighMasterInstance: one instance and what to record of it."""
    _fields_ = [("api", POINTER(_Api)), ("component", c_void_p), ("recorded", POINTER(c_uint)),
                ("recorded_count", c_size_t), ("record", POINTER(c_double)),
                ("recorded_integers", POINTER(c_uint)), ("recorded_integer_count", c_size_t),
                ("integer_record", POINTER(c_int32))]


class _Connection(Structure):
    """SleighMasterConnection: source instance/vr -> target instance/vr."""
    _fields_ = [("source", c_size_t), ("target", c_size_t), ("source_vr", c_uint),
                ("target_vr", c_uint), ("feedthrough", c_int), ("derivatives", c_int)]


class _Failure(Structure):
    _fields_ = [("status", c_int), ("instance", c_int), ("call", c_int),
                ("point", c_size_t), ("time", c_double), ("message", c_char * MESSAGE_SIZE)]


def fmi2_api(dll: Any) -> _Api:
    """The master's FMI 2.0 entry points of a library fmpy loaded (``FMU2Slave.dll``)."""
    try:
        return _Api(2, *[cast(dll[name], c_void_p).value for name in _FUNCTIONS],
                    None, None, None, None, cast(dll["fmi2GetInteger"], c_void_p).value, None)
    except AttributeError as exc:
        raise NativeMasterError(f"the FMU's binary lacks an FMI 2.0 function: {exc}") from None


def fmi3_api(dll: Any) -> _Api:
    """The master's FMI 3.0 entry points of a library fmpy loaded (``FMU3Slave.dll``):
    fmi3SetFloat64, fmi3GetFloat64, fmi3GetOutputDerivatives (None if absent), fmi3DoStep,
    fmi3GetInt32."""
    def address(name: str, required: bool = True) -> int | None:
        try:
            return cast(dll[name], c_void_p).value
        except AttributeError:
            if required:
                raise NativeMasterError(f"the FMU's binary lacks {name}") from None
            return None

    return _Api(3, None, None, None, None, None, address("fmi3SetFloat64"),
                address("fmi3GetFloat64"), address("fmi3GetOutputDerivatives", False),
                address("fmi3DoStep"), None, address("fmi3GetInt32"))


_api = fmi2_api


@dataclass(frozen=True)
class MasterInstance:
    """One initialised FMI 2.0 instance for :func:`run_master`: its entry points
    (:func:`fmi2_api`), its component pointer and the value references to record: Real
    outputs (``recorded``) and Integer outputs (``recorded_integers``)."""

    api: Any
    component: Any
    recorded: Sequence[int] = ()
    recorded_integers: Sequence[int] = ()


@dataclass(frozen=True)
class MasterConnection:
    """Output ``source_vr`` of instance ``source`` -> input ``target_vr`` of ``target``
    (indices into the instance list).  ``feedthrough``: the output depends on the source's
    inputs (orders the Gauss-Seidel exchange); ``derivatives``: hand the output derivatives
    of orders 1 and 2 to the target."""

    source: int
    source_vr: int
    target: int
    target_vr: int
    feedthrough: bool = True
    derivatives: bool = False


@dataclass(frozen=True, eq=False)
class MasterRun:
    """What :func:`run_master` recorded: per instance (points, len(recorded)) rows, the
    derivatives handed over, (points, connections, 2) (orders 1 and 2; 0 where none), and
    per instance (points, len(recorded_integers)) rows of its Integer outputs."""

    records: list[NDArray[np.float64]]
    derivatives: NDArray[np.float64]
    integer_records: list[NDArray[np.int32]]


class MasterFailure(NativeMasterError):
    """An FMI call failed inside the native master (``status``, ``instance`` index, ``call``
    name, ``point`` index, ``time`` [s]), or the arguments were refused (``status`` -1)."""

    def __init__(self, message: str, *, status: int, instance: int, call: str, point: int,
                 time: float) -> None:
        super().__init__(message)
        self.status, self.instance, self.call = status, instance, call
        self.point, self.time = point, time

    @property
    def status_name(self) -> str:
        return (STATUS_NAMES[self.status] if 0 <= self.status < len(STATUS_NAMES)
                else str(self.status))

    def where(self) -> str:
        return (f"{self.call} at t = {self.time!r} (point {self.point}) returned "
                f"{self.status_name}")


def run_master(instances: Sequence[MasterInstance], connections: Sequence[MasterConnection],
               grid: NDArray[np.float64], *, exchange: str = "gauss-seidel",
               library: str | Path | None = None) -> MasterRun:
    """Co-simulate ``instances`` over ``connections`` on ``grid`` [s] in one C call
    (``sleigh_master_run``, see master.c for the two exchange orders).  Raises
    :class:`MasterFailure` (the first failing FMI call, or refused arguments)."""
    if exchange not in EXCHANGES:
        raise NativeMasterError(f"exchange must be one of {', '.join(EXCHANGES)}, "
                                f"got {exchange!r}")
    lib = load_library(library)
    points = np.ascontiguousarray(grid, dtype=np.float64)
    count = points.size
    apis = [instance.api for instance in instances]
    vrs = [(c_uint * len(instance.recorded))(*instance.recorded) for instance in instances]
    records = [np.zeros((count, len(instance.recorded))) for instance in instances]
    integer_vrs = [(c_uint * len(instance.recorded_integers))(*instance.recorded_integers)
                   for instance in instances]
    integer_records = [np.zeros((count, len(instance.recorded_integers)), dtype=np.int32)
                       for instance in instances]
    real = POINTER(c_double)
    table = (_Instance * max(len(instances), 1))()
    for i, instance in enumerate(instances):
        table[i] = _Instance(pointer(apis[i]), instance.component, vrs[i], len(vrs[i]),
                             records[i].ctypes.data_as(real), integer_vrs[i],
                             len(integer_vrs[i]),
                             integer_records[i].ctypes.data_as(POINTER(c_int32)))
    links = (_Connection * max(len(connections), 1))()
    for j, c in enumerate(connections):
        links[j] = _Connection(c.source, c.target, c.source_vr, c.target_vr,
                               1 if c.feedthrough else 0, 1 if c.derivatives else 0)
    rates = np.zeros((count, len(connections), 2))
    failure = _Failure()
    status = lib.sleigh_master_run(table, len(instances), links, len(connections),
                                   EXCHANGES.index(exchange), points.ctypes.data_as(real), count,
                                   rates.ctypes.data_as(real), failure)
    if status != 0:
        call = (CALL_NAMES[failure.call] if 0 <= failure.call < len(CALL_NAMES)
                else f"call {failure.call}")
        raise MasterFailure(f"the native master: {failure.message.decode('utf-8', 'replace')}",
                            status=failure.status, instance=failure.instance, call=call,
                            point=int(failure.point), time=float(failure.time))
    return MasterRun(records, rates, integer_records)


def default_library_path() -> Path:
    """``$SLEIGH_MASTER_LIB``, else the library packaged in ``harness/data/``."""
    return packaged_library(defaults.MASTER_LIBRARY_STEM, defaults.MASTER_LIBRARY_ENVIRONMENT_VARIABLE)


def default_controller_path() -> Path:
    """``$SLEIGH_CTRL_FMU``, else the controller FMU packaged in ``harness/data/``."""
    override = os.environ.get(defaults.CONTROLLER_FMU_ENVIRONMENT_VARIABLE)
    if override:
        return Path(override)
    return Path(str(resources.files("harness") / "data" / defaults.CONTROLLER_FMU_FILE_NAME))


def native_available(library: str | Path | None = None,
                     controller: str | Path | None = None) -> bool:
    """Whether the native master's library and the controller FMU are both there."""
    library = Path(library) if library is not None else default_library_path()
    controller = Path(controller) if controller is not None else default_controller_path()
    return library.is_file() and controller.is_file()


def load_library(path: str | Path | None = None) -> Any:
    """The native master's CDLL (loaded once per path), or NativeMasterError."""
    path = Path(path) if path is not None else default_library_path()
    library, new = load_checked(path, "the native master library", "sleigh_master_abi", ABI,
                                NativeMasterError, ("sleigh_master_run",))
    if new:
        real_array = POINTER(c_double)
        run = library.sleigh_master_run
        run.restype = c_int
        run.argtypes = [POINTER(_Instance), c_size_t, POINTER(_Connection), c_size_t, c_int,
                        real_array, c_size_t, real_array, POINTER(_Failure)]
    return library


class ControllerFmu:
    """One FMI 2.0 co-simulation instance of the controller FMU (default
    :func:`default_controller_path`), instantiated once; :meth:`initialize` (re)starts it
    with parameter values (fmi2Reset from the second time on).  A context manager."""

    def __init__(self, path: str | Path | None = None, instance_name: str = "controller") -> None:
        from fmpy import read_model_description
        from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                               fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE, free)

        self.path = Path(path) if path is not None else default_controller_path()
        if not self.path.is_file():
            raise NativeMasterError(f"controller FMU not found: {self.path} (run ./build.sh)")
        check_archive(self.path, NativeMasterError, verify=False)
        try:
            description = read_model_description(str(self.path))
        except Exception as exc:  # fmpy raises bare Exceptions on bad archives
            raise NativeMasterError(f"cannot read {self.path}: {_first_line(exc)}") from None
        if description.fmiVersion != "2.0" or description.coSimulation is None:
            raise NativeMasterError(f"{self.path}: the native master needs an FMI 2.0 "
                                    "co-simulation controller")
        self.vr = {v.name: v.valueReference for v in description.modelVariables}
        self.types = {v.name: v.type for v in description.modelVariables}
        missing = [n for n in ("theta", "omega") + CONTROLLER_RECORDED if n not in self.vr]
        if missing:
            raise NativeMasterError(f"{self.path} is not the sleigh controller: no variable "
                                    + ", ".join(repr(n) for n in missing))
        self.message: str | None = None
        self._open = False
        self._initialized = False
        self._dir, self._cleanup, self.fmu = load_unpacked(
            self, self.path, description, FMU2Slave, instance_name, "sleigh-ctrl-",
            NativeMasterError,
            lambda detail: NativeMasterError(f"cannot load the controller FMU {self.path}: "
                                             f"{detail}"))
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = callbacks  # alive as long as the instance
        try:
            self.fmu.instantiate(callbacks=callbacks)
        except Exception:
            self.fmu.freeLibrary()
            self._cleanup()
            raise NativeMasterError(f"{self.path}: fmi2Instantiate failed: "
                                    f"{self.take_message()}") from None
        self.api = _api(self.fmu.dll)
        self._open = True

    def _log(self, env, instance, status, category, message) -> None:
        if status >= FIRST_FAILING_STATUS and message:
            self.message = message.decode("utf-8", "replace").strip()

    def take_message(self) -> str:
        message, self.message = self.message, None
        return message or "no message"

    def initialize(self, start_time: float, values: Mapping[str, float | int],
                   stop_time: float) -> None:
        """(Re)start at ``start_time`` [s], to end at ``stop_time`` [s] (the grid's last
        point: the stop-time rule of the module notes), with the parameter ``values``."""
        if not self._open:
            raise NativeMasterError(f"the controller FMU {self.path} is closed")
        fmu = self.fmu
        unknown = [name for name in values if name not in self.types]
        if unknown:
            raise NativeMasterError(f"{self.path} has no variable "
                                    + ", ".join(repr(n) for n in unknown))
        try:
            if self._initialized:
                fmu.reset()
            self._initialized = True
            fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
            fmu.enterInitializationMode()
            for name, value in values.items():
                if self.types[name] in ("Integer", "Enumeration"):
                    fmu.setInteger([self.vr[name]], [int(value)])
                elif self.types[name] == "Boolean":
                    fmu.setBoolean([self.vr[name]], [bool(value)])
                else:
                    fmu.setReal([self.vr[name]], [float(value)])
            fmu.exitInitializationMode()
        except Exception:
            raise NativeMasterError(f"the controller FMU rejected its start values: "
                                    f"{self.take_message()}") from None

    @property
    def component(self) -> Any:
        return self.fmu.component

    def close(self) -> None:
        if not self._open:
            return
        self._open = False
        release_fmi2_instance(self.fmu, terminate=self._initialized)
        self._cleanup()

    def __enter__(self) -> "ControllerFmu":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def run_native(plant: Any, controller: ControllerFmu, grid: NDArray[np.float64],
               plant_recorded: tuple[str, ...], *, derivatives: bool = True,
               library: str | Path | None = None
               ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The turn's closed loop over ``grid`` in one C call (:func:`run_master`, Gauss-Seidel:
    plant.theta, plant.omega -> controller, then controller.tau -> plant with its output
    derivatives when the plant is FMI 2.0; an FMI 3.0 plant, which has no input
    derivatives, holds tau over the step as the Python engine does): (plant rows (n, len(plant_recorded)), controller rows (n, 3) of
    :data:`CONTROLLER_RECORDED`, tau's rate and acceleration handed to the plant (n, 2)).

    ``plant`` is an FMI 2.0 or 3.0 :class:`~harness.fmu.plant.Plant`, reset at ``grid[0]``;
    ``controller`` is initialised.  Raises PlantError or NativeMasterError (one line)."""
    fmi2 = plant.fmi_version == "2.0"
    instances = [MasterInstance((fmi2_api if fmi2 else fmi3_api)(plant._fmu.dll),
                                plant._fmu.component, [plant.vr[n] for n in plant_recorded]),
                 MasterInstance(controller.api, controller.component,
                                [controller.vr[n] for n in CONTROLLER_RECORDED])]
    connections = [MasterConnection(0, plant.vr["theta"], 1, controller.vr["theta"], False),
                   MasterConnection(0, plant.vr["omega"], 1, controller.vr["omega"], False),
                   MasterConnection(1, controller.vr["tau"], 0, plant.vr["tau"], True,
                                    derivatives and plant.supports_input_derivatives)]
    if derivatives and not plant.supports_input_derivatives:
        plant.note_held_torque()
    try:
        run = run_master(instances, connections, grid, library=library)
    except MasterFailure as failure:
        raise _failure_error(plant, controller, failure) from None
    plant.time = float(np.asarray(grid)[-1])
    return run.records[0], run.records[1], run.derivatives[:, 2, :].copy()


def _failure_error(plant: Any, controller: ControllerFmu, failure: MasterFailure) -> Exception:
    if failure.status < 0:
        return failure
    where = failure.where()
    if failure.instance == 0:
        message, plant._failure_message = plant._failure_message, None
        return PlantError(f"the native master: plant {where}: {message or 'no message'}",
                          function=failure.call, status=failure.status_name)
    return NativeMasterError(f"the native master: controller {where}: "
                             f"{controller.take_message()}")
