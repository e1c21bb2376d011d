"""One co-simulation instance of any FMU, for the harness's own SSP master.

:class:`Fmi2Slave` loads an FMI 2.0 FMU with fmpy's ``FMU2Slave`` and binds the per-step
calls (``fmi2SetReal``, ``fmi2GetReal``, ``fmi2SetRealInputDerivatives``,
``fmi2GetRealOutputDerivatives``, ``fmi2DoStep``) through preallocated ctypes arrays, as
:class:`harness.fmu.plant.Fmi2Plant` does for the plant.  :class:`Fmi3Slave` loads an FMI
3.0 FMU with ``FMU3Slave`` for the native master, which steps it through ``fmi3`` calls; an
SSP binding ``name[k]`` of an FMI 3.0 array sets element ``k`` (1-based, the FMI 2.0
controller's scalar names).  :func:`open_slave` picks the class by ``fmiVersion``.  A
failing call raises :class:`~harness.errors.SspError` with the FMU's own log message.
"""
from __future__ import annotations

from ctypes import POINTER, c_double, c_int, c_size_t, c_uint, c_void_p
from pathlib import Path
from typing import Mapping, Sequence

from ..errors import SspError
from ..fmu.archive import check_archive
from ..fmu.plant import load_unpacked
from ..fmu.release import release_fmi2_instance

__all__ = ["Fmi2Slave", "Fmi3Slave", "open_slave"]

FIRST_FAILING_STATUS = 2  # fmi2Discard


def _read_description(path: Path):
    from fmpy import read_model_description

    check_archive(path, SspError, verify=False)  # safe_extract enforces
    try:
        return read_model_description(str(path))
    except Exception as exc:
        raise SspError(f"{path}: cannot read the model description: {exc}") from None


def open_slave(fmu_path: str | Path, instance_name: str) -> "Fmi2Slave | Fmi3Slave":
    """An :class:`Fmi2Slave` or :class:`Fmi3Slave` by the FMU's ``fmiVersion``."""
    version = _read_description(Path(fmu_path)).fmiVersion
    return (Fmi3Slave if version.startswith("3.") else Fmi2Slave)(fmu_path, instance_name)


def _load(slave: "Fmi2Slave | Fmi3Slave", fmu_path: str | Path, instance_name: str,
          fmu_class: type) -> object:
    """The set-up both slave classes share: the model description (of the slave's
    ``fmi_version``, co-simulation), the name tables, the FMU unpacked into a temporary folder
    (removed with the slave) and loaded as fmpy's ``fmu_class``; returns the description."""
    slave.path = Path(fmu_path)
    slave.name = instance_name
    description = _read_description(slave.path)
    if (description.fmiVersion[0] != slave.fmi_version[0]
            or description.coSimulation is None):
        raise SspError(f"{slave.path}: the harness master needs FMI 2.0 or 3.0 co-simulation "
                       f"(fmiVersion {description.fmiVersion})")
    slave.description = description
    slave.vr = {v.name: v.valueReference for v in description.modelVariables}
    slave.types = {v.name: v.type for v in description.modelVariables}
    slave.max_output_derivative_order = int(
        getattr(description.coSimulation, "maxOutputDerivativeOrder", 0) or 0)
    slave._message = None
    slave._dir, slave._cleanup, slave.fmu = load_unpacked(
        slave, slave.path, description, fmu_class, instance_name, "sleigh-ssp-", SspError,
        lambda detail: SspError(f"{instance_name} ({slave.path.name}): cannot load the FMU: "
                                f"{detail}"), passed=SspError)
    return description


class Fmi2Slave:
    """An instantiated FMI 2.0 CS slave: ``vr`` maps variable names to value references,
    ``types`` maps them to ``Real``/``Integer``/``Boolean``/``String``."""

    fmi_version = "2.0"

    def __init__(self, fmu_path: str | Path, instance_name: str) -> None:
        from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                               fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE, free)

        description = _load(self, fmu_path, instance_name, FMU2Slave)
        self.can_interpolate_inputs = bool(description.coSimulation.canInterpolateInputs)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = callbacks
        try:
            self.fmu.instantiate(callbacks=callbacks)
        except Exception:
            self.fmu.freeLibrary()
            self._cleanup()
            raise SspError(f"{instance_name}: fmi2Instantiate failed: {self._message}") from None
        dll, self._c = self.fmu.dll, self.fmu.component
        real = (c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double))
        ordered = (c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int), POINTER(c_double))
        self._set = self._bind(dll, "fmi2SetReal", real)
        self._get = self._bind(dll, "fmi2GetReal", real)
        self._set_derivatives = self._bind(dll, "fmi2SetRealInputDerivatives", ordered)
        self._get_derivatives = self._bind(dll, "fmi2GetRealOutputDerivatives", ordered)
        self._do_step = self._bind(dll, "fmi2DoStep", (c_void_p, c_double, c_double, c_int))
        self._open = True

    @staticmethod
    def _bind(dll, name, argtypes):
        function = dll[name]
        function.argtypes = argtypes
        function.restype = c_int
        return function

    def _log(self, env, instance, status, category, message) -> None:
        if status >= FIRST_FAILING_STATUS and message:
            self._message = message.decode("utf-8", "replace").strip()

    def _fail(self, what: str) -> SspError:
        message, self._message = self._message, None
        return SspError(f"{self.name}: {what} failed: {message or 'no message'}")

    def has_feedthrough(self, output: str) -> bool:
        """Whether ``output`` depends on an input (ModelStructure; no entry: assume so)."""
        for unknown in self.description.outputs:
            if unknown.variable.name == output:
                if unknown.dependencies is None:
                    return True
                return any(d.causality == "input" for d in unknown.dependencies)
        return True

    # -- set-up ---------------------------------------------------------------------------

    def vrs(self, names: Sequence[str]):
        """A ctypes array of the value references of ``names``."""
        unknown = [n for n in names if n not in self.vr]
        if unknown:
            raise SspError(f"{self.name} ({self.path.name}) has no variable "
                               + ", ".join(repr(n) for n in unknown))
        return (c_uint * len(names))(*[self.vr[n] for n in names])

    def initialize(self, start: float, stop: float, values: Mapping[str, float | int]) -> None:
        """Set-up, initialisation mode with the start ``values``, exit (FMI 2.0 order)."""
        fmu = self.fmu
        try:
            fmu.setupExperiment(startTime=start, stopTime=stop)
            fmu.enterInitializationMode()
            for name, value in values.items():
                kind = self.types.get(name)
                if kind is None:
                    raise SspError(f"{self.name} has no variable {name!r}")
                if kind == "Real":
                    fmu.setReal([self.vr[name]], [float(value)])
                elif kind in ("Integer", "Enumeration"):
                    fmu.setInteger([self.vr[name]], [int(value)])
                elif kind == "Boolean":
                    fmu.setBoolean([self.vr[name]], [bool(value)])
                else:
                    fmu.setString([self.vr[name]], [str(value)])
            fmu.exitInitializationMode()
        except SspError:
            raise
        except Exception:
            raise self._fail("initialization") from None

    # -- the hot path ---------------------------------------------------------------------

    def set_reals(self, vr, values) -> None:
        if self._set(self._c, vr, len(values), values) >= FIRST_FAILING_STATUS:
            raise self._fail("fmi2SetReal")

    def get_reals(self, vr, values) -> None:
        if self._get(self._c, vr, len(values), values) >= FIRST_FAILING_STATUS:
            raise self._fail("fmi2GetReal")

    def set_input_derivatives(self, vr, order, values) -> None:
        if self._set_derivatives(self._c, vr, len(values), order, values) >= FIRST_FAILING_STATUS:
            raise self._fail("fmi2SetRealInputDerivatives")

    def get_output_derivatives(self, vr, order, values) -> None:
        if self._get_derivatives(self._c, vr, len(values), order, values) >= FIRST_FAILING_STATUS:
            raise self._fail("fmi2GetRealOutputDerivatives")

    def do_step(self, t: float, h: float) -> None:
        if self._do_step(self._c, t, h, 1) >= FIRST_FAILING_STATUS:
            raise self._fail(f"fmi2DoStep(t = {t!r}, h = {h!r})")

    def close(self) -> None:
        if not self._open:
            return
        self._open = False
        release_fmi2_instance(self.fmu, terminate=True)
        self._cleanup()

    def __enter__(self) -> "Fmi2Slave":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Fmi3Slave:
    """An instantiated FMI 3.0 CS slave for the native master (which steps it through
    ``fmi3SetFloat64``, ``fmi3GetFloat64``, ``fmi3GetOutputDerivatives`` and ``fmi3DoStep``
    itself): the set-up half of :class:`Fmi2Slave`.  FMI 3.0 has no input derivatives, so
    ``can_interpolate_inputs`` is False."""

    fmi_version = "3.0"
    can_interpolate_inputs = False
    _log = Fmi2Slave._log
    _fail = Fmi2Slave._fail
    has_feedthrough = Fmi2Slave.has_feedthrough
    vrs = Fmi2Slave.vrs

    def __init__(self, fmu_path: str | Path, instance_name: str) -> None:
        from fmpy.fmi3 import FMU3Slave

        description = _load(self, fmu_path, instance_name, FMU3Slave)
        self._sizes = {v.name: int(v.dimensions[0].start) for v in description.modelVariables
                       if len(v.dimensions) == 1 and v.dimensions[0].start is not None}
        try:
            self.fmu.instantiate(logMessage=lambda env, status, category, message:
                                 self._log(env, None, status, category, message))
        except Exception:
            self.fmu.freeLibrary()
            self._cleanup()
            raise SspError(f"{instance_name}: fmi3InstantiateCoSimulation failed: "
                           f"{self._message}") from None
        self._open = True

    def _array_values(self, values: Mapping[str, float | int]) -> dict[str, float | int | list]:
        """``values`` with every ``name[k]`` of an FMI 3.0 array folded into the array's
        whole value (its start values with those elements replaced)."""
        folded: dict[str, float | int | list] = {}
        for name, value in values.items():
            base, bracket, rest = name.partition("[")
            if bracket and base in self._sizes and name not in self.vr:
                index = rest[:-1] if rest.endswith("]") else ""
                if not index.isdigit() or not 1 <= int(index) <= self._sizes[base]:
                    raise SspError(f"{self.name}: {name!r}: {base} has elements 1 .. "
                                   f"{self._sizes[base]}")
                if base not in folded:
                    folded[base] = list(self.fmu.getFloat64([self.vr[base]],
                                                            nValues=self._sizes[base]))
                folded[base][int(index) - 1] = value
            else:
                folded[name] = value
        return folded

    def initialize(self, start: float, stop: float, values: Mapping[str, float | int]) -> None:
        """Initialisation mode with the start ``values``, exit (FMI 3.0 order)."""
        fmu = self.fmu
        try:
            fmu.enterInitializationMode(startTime=start, stopTime=stop)
            for name, value in self._array_values(values).items():
                kind = self.types.get(name)
                if kind is None:
                    raise SspError(f"{self.name} has no variable {name!r}")
                vr = [self.vr[name]]
                if isinstance(value, list):
                    fmu.setFloat64(vr, [float(v) for v in value])
                elif kind in ("Float64", "Float32"):
                    fmu.setFloat64(vr, [float(value)])
                elif kind in ("Int32", "Enumeration"):
                    fmu.setInt32(vr, [int(value)])
                elif kind == "Boolean":
                    fmu.setBoolean(vr, [bool(value)])
                else:
                    fmu.setString(vr, [str(value)])
            fmu.exitInitializationMode()
        except SspError:
            raise
        except Exception:
            raise self._fail("initialization") from None

    def close(self) -> None:
        if not self._open:
            return
        self._open = False
        release_fmi2_instance(self.fmu, terminate=True)  # fmpy's FMU3Slave has the same calls
        self._cleanup()

    def __enter__(self) -> "Fmi3Slave":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
