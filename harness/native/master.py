"""The ctypes binding of the native master (``master.c``) and the controller FMU it steps.

:func:`run_native` runs the plant (an :class:`~harness.fmu.plant.Fmi2Plant`, already reset)
and a :class:`ControllerFmu` (already initialised) over a communication grid in one C call
(``sleigh_master_run``): the exchange order of the harness master of
:mod:`harness.system.masters` (Gauss-Seidel, the controller's output derivatives of order 1
and 2 handed to the plant), the plant's outputs (:data:`~harness.fmu.plant.OUTPUT_NAMES`)
and the controller's :data:`CONTROLLER_RECORDED` written into numpy arrays.  The C side is
handed the FMI function pointers of the libraries fmpy loaded and the component pointers,
so nothing is loaded twice.  A failing FMI call stops the loop; it comes back as one
:class:`~harness.errors.PlantError` (plant) or :class:`~harness.errors.NativeMasterError`
(controller) with the call, the time and the FMU's own logged message.

The library is ``$SLEIGH_MASTER_LIB`` or ``harness/data/sleigh_master.so`` (package data);
the controller FMU ``$SLEIGH_CTRL_FMU`` or ``harness/data/SleighController.fmu``.
"""
from __future__ import annotations

import os
import shutil
import sys
import weakref
from ctypes import CDLL, POINTER, Structure, c_double, c_int, c_size_t, c_uint, c_void_p, cast
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from ..errors import NativeMasterError, PlantError
from ..fmu.archive import check_archive, unpack_fmu
from ..fmu.binary import check_library
from ..fmu.plant import temporary_folder
from ..fmu.release import release_fmi2_instance

__all__ = ["ControllerFmu", "run_native", "native_available", "default_library_path",
           "default_controller_path", "load_library", "CONTROLLER_RECORDED", "ABI"]

ABI = 1
CONTROLLER_RECORDED = ("tau", "theta_mean", "heading_torque")
CALL_NAMES = ("fmi2GetReal", "fmi2SetReal", "fmi2GetRealOutputDerivatives",
              "fmi2SetRealInputDerivatives", "fmi2DoStep")
STATUS_NAMES = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
FIRST_FAILING_STATUS = 2  # fmi2Discard
_FUNCTIONS = ("fmi2SetReal", "fmi2GetReal", "fmi2SetRealInputDerivatives",
              "fmi2GetRealOutputDerivatives", "fmi2DoStep")


class _Api(Structure):
    """SleighMasterApi: the FMI 2.0 entry points of one instance (function pointers)."""
    _fields_ = [("set_real", c_void_p), ("get_real", c_void_p),
                ("set_input_derivatives", c_void_p), ("get_output_derivatives", c_void_p),
                ("do_step", c_void_p)]


class _Failure(Structure):
    _fields_ = [("status", c_int), ("instance", c_int), ("call", c_int),
                ("point", c_size_t), ("time", c_double)]


class _Links(Structure):
    _fields_ = [(name, c_uint) for name in ("plant_theta", "plant_omega", "plant_tau",
                                            "controller_theta", "controller_omega",
                                            "controller_tau")]


def _api(dll: Any) -> _Api:
    try:
        return _Api(*[cast(dll[name], c_void_p).value for name in _FUNCTIONS])
    except AttributeError as exc:
        raise NativeMasterError(f"the FMU's binary lacks an FMI 2.0 function: {exc}") from None


def default_library_path() -> Path:
    """``$SLEIGH_MASTER_LIB``, else the library packaged in ``harness/data/``."""
    override = os.environ.get(defaults.MASTER_LIBRARY_ENVIRONMENT_VARIABLE)
    if override:
        return Path(override)
    extension = ".dll" if sys.platform == "win32" else (
        ".dylib" if sys.platform == "darwin" else ".so")
    return Path(str(resources.files("harness") / "data"
                    / (defaults.MASTER_LIBRARY_STEM + extension)))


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


_LIBRARIES: dict[str, Any] = {}


def load_library(path: str | Path | None = None) -> Any:
    """The native master's CDLL (loaded once per path), or NativeMasterError."""
    path = Path(path) if path is not None else default_library_path()
    key = str(path)
    if key in _LIBRARIES:
        return _LIBRARIES[key]
    if not path.is_file():
        raise NativeMasterError(f"the native master library is missing: {path} (run ./build.sh)")
    check_library(path, NativeMasterError)
    try:
        library = CDLL(str(path))
        abi = library.sleigh_master_abi
        run = library.sleigh_master_run
    except (OSError, AttributeError) as exc:
        raise NativeMasterError(f"cannot load the native master {path}: {exc}") from None
    abi.restype = c_int
    abi.argtypes = []
    if abi() != ABI:
        raise NativeMasterError(f"{path} has ABI {abi()}, the binding needs {ABI} "
                                "(rebuild with ./build.sh)")
    vr_array, real_array = POINTER(c_uint), POINTER(c_double)
    run.restype = c_int
    run.argtypes = [POINTER(_Api), c_void_p, POINTER(_Api), c_void_p, POINTER(_Links), c_int,
                    real_array, c_size_t, vr_array, c_size_t, real_array, vr_array, c_size_t,
                    real_array, POINTER(_Failure)]
    _LIBRARIES[key] = library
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
        self._dir = temporary_folder("sleigh-ctrl-")
        self._cleanup = weakref.finalize(self, shutil.rmtree, self._dir, True)
        try:
            unpack_fmu(self.path, self._dir, description, NativeMasterError)
            self.fmu = FMU2Slave(guid=description.guid, unzipDirectory=self._dir,
                                 modelIdentifier=description.coSimulation.modelIdentifier,
                                 instanceName=instance_name)
        except Exception as exc:
            self._cleanup()
            raise NativeMasterError(f"cannot load the controller FMU {self.path}: "
                                    f"{_first_line(exc)}") from None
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

    def initialize(self, start_time: float, values: Mapping[str, float | int]) -> None:
        """(Re)start at ``start_time`` [s] with the parameter ``values`` by name."""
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
            fmu.setupExperiment(startTime=start_time)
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
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The closed loop over ``grid`` in one C call: (plant rows (n, len(plant_recorded)),
    controller rows (n, 3) of :data:`CONTROLLER_RECORDED`).

    ``plant`` is an FMI 2.0 :class:`~harness.fmu.plant.Plant`, reset at ``grid[0]``;
    ``controller`` is initialised.  Raises PlantError or NativeMasterError (one line)."""
    lib = load_library(library)
    if not getattr(plant, "supports_input_derivatives", False):
        raise NativeMasterError("the native master needs an FMI 2.0 plant")
    points = np.ascontiguousarray(grid, dtype=np.float64)
    count = points.size
    plant_vr = (c_uint * len(plant_recorded))(*[plant.vr[n] for n in plant_recorded])
    ctrl_vr = (c_uint * len(CONTROLLER_RECORDED))(*[controller.vr[n] for n in CONTROLLER_RECORDED])
    plant_rows = np.empty((count, len(plant_recorded)))
    ctrl_rows = np.empty((count, len(CONTROLLER_RECORDED)))
    links = _Links(plant.vr["theta"], plant.vr["omega"], plant.vr["tau"],
                   controller.vr["theta"], controller.vr["omega"], controller.vr["tau"])
    plant_api = _api(plant._fmu.dll)
    failure = _Failure()
    real = POINTER(c_double)
    status = lib.sleigh_master_run(
        plant_api, plant._fmu.component, controller.api, controller.component, links,
        1 if derivatives else 0, points.ctypes.data_as(real), count,
        plant_vr, len(plant_vr), plant_rows.ctypes.data_as(real),
        ctrl_vr, len(ctrl_vr), ctrl_rows.ctypes.data_as(real), failure)
    if status >= FIRST_FAILING_STATUS:
        raise _failure_error(plant, controller, failure)
    plant.time = float(points[-1])
    return plant_rows, ctrl_rows


def _failure_error(plant: Any, controller: ControllerFmu, failure: _Failure) -> Exception:
    function = (CALL_NAMES[failure.call] if 0 <= failure.call < len(CALL_NAMES)
                else f"call {failure.call}")
    status = (STATUS_NAMES[failure.status] if 0 <= failure.status < len(STATUS_NAMES)
              else str(failure.status))
    where = f"{function} at t = {failure.time!r} (point {failure.point}) returned {status}"
    if failure.instance == 0:
        message, plant._failure_message = plant._failure_message, None
        return PlantError(f"the native master: plant {where}: {message or 'no message'}",
                          function=function, status=status)
    return NativeMasterError(f"the native master: controller {where}: "
                             f"{controller.take_message()}")
