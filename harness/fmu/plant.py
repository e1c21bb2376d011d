"""The plant: one co-simulation instance of the sleigh FMU, FMI 2.0 or FMI 3.0, behind one
interface.

:func:`open_plant` reads the FMU's ``fmiVersion`` and returns an :class:`Fmi2Plant` or an
:class:`Fmi3Plant`; both are context managers with the same methods (:meth:`Plant.reset`,
:meth:`Plant.step`, :meth:`Plant.advance`, :meth:`Plant.sample`, :meth:`Plant.outputs`,
:meth:`Plant.state`, :meth:`Plant.save`/:meth:`Plant.restore`/:meth:`Plant.discard`,
:meth:`Plant.directional_derivatives`) and raise only :class:`~harness.errors.PlantError`.

The harness acts as an external controller: at every communication point it sets the
torque ``tau`` (N m).  An FMI 2.0 plant also takes its first and second time derivatives
(``fmi2SetRealInputDerivatives``) and integrates the Taylor polynomial of the torque over
the step.  FMI 3.0 has no input derivatives: an :class:`Fmi3Plant` holds ``tau`` over the
step (zero-order hold, a first-order error in the step) and says so once in the
``harness`` log.  The FMU's own forcing ``forcing_amplitude * sin(forcing_frequency * t +
forcing_phase)`` is added to ``tau`` inside the FMU (exact at any step).

fmpy 0.3.32's ``simulate_fmu(..., set_input_derivatives=True)`` fails (a fixed buffer of 9
values), so the FMU is stepped here, one call at a time, through preallocated ctypes arrays
and fmpy's documented per-function wrappers (``fmi2DoStep``, ``fmi3SetFloat64``, ...).

Value references come from the FMU's own model description, never from a copy.

Why this module is long: the common Plant and its two FMI versions belong together (the
subclasses are translation tables of a dozen small methods each); open_plant chooses
between them, so a split would need a fourth module only to avoid an import cycle.
"""
from __future__ import annotations

import hashlib
import logging
import os
import shutil
import tempfile
import weakref
from ctypes import POINTER, byref, c_bool, c_double, c_int, c_size_t, c_uint, c_void_p
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .. import defaults
from ..errors import PlantError
from .archive import check_archive, safe_extract, unpack_fmu
from ..parameters import SleighParameters
from .binary import check_library, fmu_library_path

__all__ = ["Plant", "Fmi2Plant", "Fmi3Plant", "open_plant", "default_fmu_path", "remove_unpacked_fmus",
           "remove_stale_unpacked", "temporary_folder", "load_unpacked",
           "TEMPORARY_PREFIXES",
           "ForcingSpec", "Tolerances", "STATE_NAMES", "OUTPUT_NAMES", "START_NAMES"]

LOG = logging.getLogger("harness")

STATE_NAMES = ("u", "omega", "theta", "x", "y", "phi", "phi_dot")
OUTPUT_NAMES = STATE_NAMES + ("kinetic_energy", "constraint_force")
#: Parameters set at every reset, in the order of the values Plant.reset builds.
START_NAMES = ("m", "I", "I_r", "b", "c", "forcing_amplitude", "forcing_frequency",
               "forcing_phase", "rel_tol", "abs_tol")
#: The plant's switch of its variational equations of (u, omega) and their four outputs
#: d(u, omega)(t) / d(u, omega)(t_0), row-major (an FMU without them still runs; see
#: :attr:`Plant.has_sensitivities`).
SENSITIVITY_SWITCH = "sensitivities"
SENSITIVITY_NAMES = ("du_du0", "du_domega0", "domega_du0", "domega_domega0")
#: Every variable the harness reads or writes (checked against the model description).
REQUIRED_NAMES = ("tau",) + OUTPUT_NAMES + START_NAMES
#: FMI status codes (the same numbers in FMI 2.0 and 3.0) and their names.
STATUS_NAMES = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
FIRST_FAILING_STATUS = 2  # Discard


class _CallFailed(Exception):
    """An FMI function returned Discard, Error or Fatal (turned into a PlantError)."""

    def __init__(self, function: str, status: int) -> None:
        super().__init__(f"{function} returned status {status}")
        self.function = function
        self.status = status


def _bind(dll: Any, name: str, argtypes: Sequence[Any]) -> Any:
    """Our own ctypes binding of one FMI C function (``int name(argtypes...)``): a fresh
    function pointer, so fmpy's per-call wrappers and argument logging are bypassed on the
    hot path.  The FMI 2.0 and 3.0 C APIs are fixed by their standards."""
    function = dll[name]
    function.argtypes = list(argtypes)
    function.restype = c_int
    return function


def default_fmu_path(fmi_version: str = "2.0") -> Path:
    """The FMU used when no path is given: ``$SLEIGH_FMU`` (``$SLEIGH_FMU3`` for FMI 3.0),
    else the FMU packaged as data of the ``harness`` package (``harness/data/``, copied
    there by ``./build.sh`` and shipped inside the wheel)."""
    variable, name = ((defaults.FMU3_ENVIRONMENT_VARIABLE, defaults.FMU3_FILE_NAME)
                      if fmi_version.startswith("3") else
                      (defaults.FMU_ENVIRONMENT_VARIABLE, defaults.FMU_FILE_NAME))
    override = os.environ.get(variable)
    if override:
        return Path(override)
    return Path(str(resources.files("harness") / "data" / name))


@dataclass(frozen=True)
class ForcingSpec:
    """The FMU's built-in open-loop torque A sin(Omega t + phase) (N m, rad/s, rad)."""
    amplitude: float = 0.0
    frequency: float = defaults.FORCING_FREQUENCY
    phase: float = 0.0


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of the FMU's embedded Dormand-Prince integrator."""
    rel_tol: float = defaults.REL_TOL
    abs_tol: float = defaults.ABS_TOL


#: Prefix of the folders FMUs are unpacked into (``sleigh-fmu-PID-XXXX`` in the temporary
#: directory): the pid lets a later process remove the folders of a killed one.
UNPACK_PREFIX = "sleigh-fmu-"
#: Prefixes of every temporary folder the harness makes (:func:`temporary_folder`): plants,
#: the native master's controller, the SSP slaves, the SSP master's archive, the bench.
TEMPORARY_PREFIXES = (UNPACK_PREFIX, "sleigh-ctrl-", "sleigh-ssp-", "sleigh-system-",
                      "sleigh-bench-")
#: Unpacked folders of this process's open plants.
_LIVE_UNPACKED: set[str] = set()
_stale_checked = False


def _remove_unpacked(folder: str) -> None:
    _LIVE_UNPACKED.discard(folder)
    shutil.rmtree(folder, ignore_errors=True)


def remove_unpacked_fmus() -> None:
    """Remove every FMU this process has unpacked (for an emergency exit: a worker told to
    stop by a signal, which then leaves through ``os._exit``)."""
    for folder in list(_LIVE_UNPACKED):
        _remove_unpacked(folder)


def _pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as stream:
            return stream.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except FileNotFoundError:
        return False
    except (OSError, IndexError):
        pass
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_stale_unpacked() -> None:
    """Once per process: :func:`remove_stale_unpacked`."""
    global _stale_checked
    if not _stale_checked:
        _stale_checked = True
        remove_stale_unpacked()


def temporary_folder(prefix: str) -> str:
    """A new folder ``PREFIX{pid}-XXXX`` in the temporary directory (``prefix`` one of
    :data:`TEMPORARY_PREFIXES`), after removing, once per process, the folders that dead
    processes left (:func:`remove_stale_unpacked`)."""
    assert prefix in TEMPORARY_PREFIXES, prefix
    _remove_stale_unpacked()
    return tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-")


def load_unpacked(owner: object, path: Path, description: Any, fmu_class: type,
                  instance_name: str, prefix: str, error: type[Exception], failure: Any,
                  passed: type[Exception] | None = None) -> tuple[str, Any, Any]:
    """The FMU at ``path`` unpacked (:func:`~harness.fmu.archive.unpack_fmu`) into a
    :func:`temporary_folder` removed with ``owner``, and loaded as fmpy's ``fmu_class``:
    (folder, its cleanup, the fmpy object).  ``error``: the class :func:`unpack_fmu` raises.
    On any failure the folder is removed and ``failure(first line of the error)`` is raised,
    except errors of type ``passed``, which are raised as they are."""
    folder = temporary_folder(prefix)
    cleanup = weakref.finalize(owner, shutil.rmtree, folder, True)
    try:
        unpack_fmu(path, folder, description, error)
        fmu = fmu_class(guid=description.guid, unzipDirectory=folder,
                        modelIdentifier=description.coSimulation.modelIdentifier,
                        instanceName=instance_name)
    except Exception as exc:
        cleanup()
        if passed is not None and isinstance(exc, passed):
            raise
        text = str(exc).strip()
        raise failure(text.splitlines()[0] if text else type(exc).__name__) from None
    return folder, cleanup, fmu


def remove_stale_unpacked() -> None:
    """Remove the temporary folders (:data:`TEMPORARY_PREFIXES`) of processes that no
    longer exist (e.g. processes killed with SIGKILL, which no cleanup of their own
    survives); a folder of a live process, or of another user, is left alone."""
    root = Path(tempfile.gettempdir())
    try:
        entries = [(prefix, entry) for prefix in TEMPORARY_PREFIXES
                   for entry in root.glob(prefix + "*-*")]
    except OSError:
        return
    for prefix, entry in entries:
        pid_text = entry.name[len(prefix):].split("-", 1)[0]
        if not pid_text.isdigit() or int(pid_text) == os.getpid() or _pid_alive(int(pid_text)):
            continue
        try:
            if entry.is_dir() and entry.stat().st_uid == os.getuid():
                shutil.rmtree(entry, ignore_errors=True)
        except OSError:
            pass


#: The model descriptions read in this process, by the sha256 of the FMU's bytes: one
#: command opens the same FMU several times (the feedforward's design, the controllers, the
#: run), and fmpy's parse of its XML costs ~7 ms each time, hashing a 0.5 MB FMU ~0.3 ms.
#: The newest :data:`DESCRIPTION_CACHE_SIZE` are kept (nothing mutates them); FMUs above
#: :data:`DESCRIPTION_CACHE_BYTES` are parsed every time.
_DESCRIPTIONS: dict[bytes, tuple[str, Any]] = {}
DESCRIPTION_CACHE_SIZE = 16
DESCRIPTION_CACHE_BYTES = 16 * 2**20


def _fmi_version(path: Path) -> tuple[str, Any]:
    """(fmiVersion, model description) of the FMU at ``path``, or PlantError."""
    from fmpy import read_model_description

    if not path.is_file():
        raise PlantError(f"FMU not found: {path} (run ./build.sh to build it, or pass --fmu)")
    key = None
    try:
        if path.stat().st_size <= DESCRIPTION_CACHE_BYTES:
            key = hashlib.sha256(path.read_bytes()).digest()
    except OSError as exc:
        raise PlantError(f"cannot read {path}: {exc.strerror or exc}") from None
    known = _DESCRIPTIONS.get(key) if key is not None else None
    if known is not None:
        return known
    check_archive(path, PlantError, verify=False)  # safe_extract enforces while inflating
    try:
        description = read_model_description(str(path))
    except Exception as exc:  # fmpy raises bare Exceptions on bad archives and XML
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise PlantError(f"cannot read {path}: {message}") from None
    known = (str(description.fmiVersion), description)
    if key is not None:
        while len(_DESCRIPTIONS) >= DESCRIPTION_CACHE_SIZE:
            _DESCRIPTIONS.pop(next(iter(_DESCRIPTIONS)), None)
        _DESCRIPTIONS[key] = known
    return known


def open_plant(path: str | Path | None = None,
               parameters: SleighParameters = SleighParameters(),
               tolerances: Tolerances = Tolerances(), instance_name: str = "sleigh",
               fmi_version: str | None = None) -> "Plant":
    """Load the FMU at ``path`` (default :func:`default_fmu_path`) as a :class:`Plant` of
    its FMI version.  Use it as a context manager (``with open_plant() as plant:``).

    ``fmi_version`` ("2.0" or "3.0"), when given, is required of the FMU.

    Raises:
        PlantError: missing or unreadable FMU, another FMI version than required, a
            variable the harness needs missing, no binary for this platform, or an
            instantiation the FMU refuses (e.g. a changed GUID).
    """
    fmu_path = Path(path) if path is not None else default_fmu_path(fmi_version or "2.0")
    version, description = _fmi_version(fmu_path)
    if fmi_version is not None and version.split(".")[0] != fmi_version.split(".")[0]:
        raise PlantError(f"{fmu_path} is an FMI {version} FMU; FMI {fmi_version} is required")
    if version.startswith("2."):
        cls: type[Plant] = Fmi2Plant
    elif version.startswith("3."):
        cls = Fmi3Plant
    else:
        raise PlantError(f"{fmu_path}: unsupported fmiVersion {version!r} (need 2.0 or 3.0)")
    return cls(fmu_path, parameters, tolerances, instance_name, _description=description)


class Plant:
    """One co-simulation instance of the sleigh FMU (use :func:`open_plant`).

    Instantiated once; :meth:`reset` re-initialises it (new start state, forcing, start
    time) without reloading the library, which is what makes thousands of short runs
    cheap.  ``time`` is the current communication point [s].
    """

    fmi_version = ""
    #: Whether :meth:`step` passes the torque's derivatives to the FMU.
    supports_input_derivatives = False

    def __init__(self, fmu_path: str | Path | None = None,
                 params: SleighParameters = SleighParameters(),
                 tolerances: Tolerances = Tolerances(), instance_name: str = "sleigh",
                 *, _description: Any = None) -> None:
        path = Path(fmu_path) if fmu_path is not None else default_fmu_path(self.fmi_version)
        if _description is None:
            version, _description = _fmi_version(path)
            if version.split(".")[0] != self.fmi_version.split(".")[0]:
                raise PlantError(f"{path} is an FMI {version} FMU, not FMI {self.fmi_version} "
                                 "(use open_plant to choose by version)")
        self.path = path
        self.model_description = _description
        self.params = params
        self.tolerances = tolerances
        if _description.coSimulation is None:
            raise PlantError(f"{path} has no co-simulation interface")
        self.vr = {v.name: v.valueReference for v in _description.modelVariables}
        missing = [name for name in REQUIRED_NAMES if name not in self.vr]
        if missing:
            raise PlantError(f"{path} is not the sleigh FMU: no variable "
                             + ", ".join(repr(n) for n in missing))
        self._closed = True
        self._failure_message: str | None = None
        self._unzip_dir = temporary_folder(UNPACK_PREFIX)
        _LIVE_UNPACKED.add(self._unzip_dir)
        # Removes the unpacked FMU even if close() is never called (at exit at the latest).
        self._cleanup = weakref.finalize(self, _remove_unpacked, self._unzip_dir)
        try:
            try:
                safe_extract(path, self._unzip_dir, PlantError)
            except OSError as exc:
                raise PlantError(f"cannot unpack {path}: {exc.strerror or exc}") from None
            binary = self._binary_path()
            if not binary.is_file():
                raise PlantError(f"{path} has no binary for this platform ({binary.parent.name}/"
                                 f"{binary.name} missing)")
            check_library(binary, PlantError,
                          f"{path} (binaries/{binary.parent.name}/{binary.name})")
            self._instantiate(instance_name)
        except BaseException:
            self._cleanup()
            raise
        self._closed = False
        self._state_vr = (c_uint * len(STATE_NAMES))(*[self.vr[n] for n in STATE_NAMES])
        self._state_value = (c_double * len(STATE_NAMES))()
        self._state_view = np.frombuffer(self._state_value, dtype=np.float64)
        self._output_vr = (c_uint * len(OUTPUT_NAMES))(*[self.vr[n] for n in OUTPUT_NAMES])
        self._output_value = (c_double * len(OUTPUT_NAMES))()
        self._output_view = np.frombuffer(self._output_value, dtype=np.float64)
        self._start_names = START_NAMES + STATE_NAMES
        self._start_vr = (c_uint * len(self._start_names))(
            *[self.vr[n] for n in self._start_names])
        self._start_value = (c_double * len(self._start_names))()
        self._tau_vr = (c_uint * 1)(self.vr["tau"])
        self._tau_value = (c_double * 1)()
        #: Whether the FMU integrates the variational equations of (u, omega) on request
        #: (``reset(..., sensitivities=True)``, then :meth:`sensitivities`).
        self.has_sensitivities = all(n in self.vr for n in (SENSITIVITY_SWITCH,) + SENSITIVITY_NAMES)
        self._with_sensitivities = False
        if self.has_sensitivities:
            names = self._start_names + (SENSITIVITY_SWITCH,)
            self._sensitive_start_vr = (c_uint * len(names))(*[self.vr[n] for n in names])
            self._sensitive_start_value = (c_double * len(names))()
            self._sensitivity_vr = (c_uint * 4)(*[self.vr[n] for n in SENSITIVITY_NAMES])
            self._sensitivity_value = (c_double * 4)()
            self._sensitivity_view = np.frombuffer(self._sensitivity_value, dtype=np.float64)
        self.time = 0.0
        self._initialized = False

    # -- the FMI-version-specific part (subclasses) ---------------------------------------

    def _binary_path(self) -> Path:
        raise NotImplementedError

    def _instantiate(self, instance_name: str) -> None:
        raise NotImplementedError

    # -- errors ---------------------------------------------------------------------------

    def _log(self, status: int, message: bytes | None) -> None:
        """The FMU's logger: keep the last discard/error message for the PlantError."""
        if status >= FIRST_FAILING_STATUS and message:
            self._failure_message = message.decode("utf-8", "replace").strip()

    def _error(self, what: str, exc: BaseException) -> PlantError:
        """A PlantError for a failed FMI call: the FMU's own message if it logged one."""
        function = getattr(exc, "function", None)
        status = getattr(exc, "status", None)
        status_name = (STATUS_NAMES[status] if isinstance(status, int)
                       and 0 <= status < len(STATUS_NAMES) else None)
        message, self._failure_message = self._failure_message, None
        detail = message or (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        return PlantError(f"{what}: {detail}", function=function, status=status_name)

    def _check_open(self) -> None:
        if self._closed:
            raise PlantError(f"the plant of {self.path} is closed")

    # -- lifecycle ------------------------------------------------------------------------

    def reset(self, initial_state: Sequence[float] | None = None,
              forcing: ForcingSpec = ForcingSpec(), start_time: float = 0.0,
              sensitivities: bool = False) -> None:
        """(Re)initialise: parameters, forcing, start time [s] and states.

        ``initial_state`` is (u, omega, theta, x, y, phi, phi_dot) in SI units, or a prefix
        of it (e.g. just (u, omega)); missing entries are 0.  ``sensitivities``: the FMU
        integrates the variational equations of (u, omega) from here (:meth:`sensitivities`;
        PlantError if it has none).
        """
        self._check_open()
        if sensitivities and not self.has_sensitivities:
            raise PlantError(f"{self.path} has no sensitivities (the parameter "
                             f"{SENSITIVITY_SWITCH} and the outputs {', '.join(SENSITIVITY_NAMES)})")
        values = self.start_values(initial_state, forcing)
        target = self._sensitive_start_value if sensitivities else self._start_value
        for k, value in enumerate(values):
            target[k] = value
        if sensitivities:
            target[len(values)] = 1.0
        self._with_sensitivities = bool(sensitivities)
        try:
            if self._initialized:
                self._reset()
            self._initialized = True  # from here on the next reset needs fmiReset
            self._initialize(float(start_time))
        except Exception as exc:
            raise self._error("the FMU rejected its start values", exc) from None
        self.time = float(start_time)

    def start_values(self, initial_state: Sequence[float] | None = None,
                     forcing: ForcingSpec = ForcingSpec()) -> list[float]:
        """The values :meth:`reset` sets, in the order of ``START_NAMES + STATE_NAMES``
        (also the start values of the shooting kernel, :mod:`harness.native.shooting`)."""
        state = np.zeros(len(STATE_NAMES))
        if initial_state is not None:
            try:
                given = np.asarray(initial_state, dtype=float).ravel()
            except (TypeError, ValueError):
                raise PlantError(f"initial_state must be numbers, got {initial_state!r}") from None
            if given.size > len(STATE_NAMES):
                raise PlantError(f"initial_state has {given.size} entries, "
                                 f"at most {len(STATE_NAMES)}")
            state[:given.size] = given
        p = self.params
        return [p.mass, p.inertia, p.rotor_inertia, p.wheel_offset, p.damping,
                forcing.amplitude, forcing.frequency, forcing.phase,
                self.tolerances.rel_tol, self.tolerances.abs_tol] + state.tolist()

    def close(self) -> None:
        """Terminate and free the instance and remove the unpacked FMU (idempotent)."""
        if self._closed:
            return
        self._closed = True
        try:
            if self._initialized:
                try:
                    self._terminate()
                except Exception:  # a discarded step: freeing is all that is left to do
                    pass
            self._free()
        finally:
            self._cleanup()

    def __enter__(self) -> "Plant":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- stepping -------------------------------------------------------------------------

    def step(self, step_size: float, torque: float = 0.0, torque_rate: float | None = None,
             torque_accel: float | None = None) -> None:
        """Advance by ``step_size`` [s] with ``tau`` = torque [N m] and, when given (and the
        FMI version has input derivatives), its first and second derivatives [N m/s,
        N m/s^2]."""
        if self._closed:
            self._check_open()
        self._tau_value[0] = torque
        try:
            self._set_torque(torque_rate, torque_accel)
        except Exception as exc:
            raise self._error(f"setting tau = {torque!r} at t = {self.time}", exc) from None
        self.advance(step_size)

    def advance(self, step_size: float) -> None:
        """Advance by ``step_size`` seconds, ``tau`` left as it is (0 after :meth:`reset`:
        only the built-in forcing acts)."""
        if self._closed:
            self._check_open()
        try:
            self._do_step(self.time, step_size)
        except Exception as exc:
            raise self._error(f"{self._do_step_name} from t = {self.time} by {step_size} failed",
                              exc) from None
        # Accumulate the same way the FMU does, so the next point matches it.
        self.time = self.time + step_size

    def sample(self, times: Sequence[float], outputs: bool = True) -> np.ndarray:
        """Rows of :meth:`outputs` (or, with ``outputs=False``, :meth:`state`) now and after
        advancing to each later entry of ``times`` [s] (``times[0]`` is the current time),
        with no external torque (the built-in forcing only).

        Shape ``(len(times), 9)`` or ``(len(times), 7)``; one doStep per interval.  This is
        the controller-free sampling primitive; every loop with a controller is
        :func:`harness.simulation.run_closed_loop`.
        """
        vr, buffer, view = ((self._output_vr, self._output_value, self._output_view)
                            if outputs else
                            (self._state_vr, self._state_value, self._state_view))
        rows = np.empty((len(times), len(buffer)))
        self._read(vr, buffer)
        rows[0] = view
        for k in range(1, len(times)):
            self.advance(times[k] - self.time)
            self._read(vr, buffer)
            rows[k] = view
        return rows

    # -- reading --------------------------------------------------------------------------

    def _read(self, vr, buffer) -> None:
        if self._closed:
            self._check_open()
        try:
            self._get_reals(vr, buffer)
        except Exception as exc:
            raise self._error(f"reading the outputs at t = {self.time}", exc) from None

    def read_outputs(self) -> list[float]:
        """The outputs as a list of floats in the order of :data:`OUTPUT_NAMES` (the
        cheapest read; :meth:`outputs` gives an array)."""
        self._read(self._output_vr, self._output_value)
        return self._output_value[:]

    def sensitivities(self) -> np.ndarray:
        """d(u, omega) / d(u, omega)(t_0) (2 x 2), t_0 the last :meth:`reset`, which asked for
        them (the monodromy matrix of the period map after one forcing period)."""
        if not self._with_sensitivities:
            raise PlantError("the plant was reset without sensitivities")
        self._read(self._sensitivity_vr, self._sensitivity_value)
        return self._sensitivity_view.copy().reshape(2, 2)

    def _start_arrays(self):
        """The value references and values of the last reset's start values."""
        if self._with_sensitivities:
            return self._sensitive_start_vr, self._sensitive_start_value
        return self._start_vr, self._start_value

    def state(self) -> np.ndarray:
        """(u, omega, theta, x, y, phi, phi_dot), SI units."""
        self._read(self._state_vr, self._state_value)
        return self._state_view.copy()

    def outputs(self) -> np.ndarray:
        """The states followed by kinetic_energy (J) and constraint_force (N), in the order
        of :data:`OUTPUT_NAMES`."""
        self._read(self._output_vr, self._output_value)
        return self._output_view.copy()

    # -- FMU state ------------------------------------------------------------------------

    def save(self) -> tuple[Any, float]:
        """An opaque FMU state (fmiGetFMUstate) and the time; pair with :meth:`restore` and
        free with :meth:`discard`."""
        self._check_open()
        try:
            return (self._get_fmu_state(), self.time)
        except Exception as exc:
            raise self._error("saving the FMU state", exc) from None

    def restore(self, saved: tuple[Any, float]) -> None:
        self._check_open()
        state, time = saved
        try:
            self._set_fmu_state(state)
        except Exception as exc:
            raise self._error("restoring the FMU state", exc) from None
        self.time = time

    def discard(self, saved: tuple[Any, float]) -> None:
        self._check_open()
        try:
            self._free_fmu_state(saved[0])
        except Exception as exc:
            raise self._error("freeing the FMU state", exc) from None

    def directional_derivatives(self, unknowns: Sequence[str], knowns: Sequence[str],
                                seed: Sequence[float]) -> np.ndarray:
        """d(unknowns)/d(knowns) . seed at the current point (fmiGetDirectionalDerivative)."""
        self._check_open()
        try:
            unknown_vrs = [self.vr[n] for n in unknowns]
            known_vrs = [self.vr[n] for n in knowns]
        except KeyError as exc:
            raise PlantError(f"no variable {exc.args[0]!r} in {self.path}") from None
        try:
            return np.array(self._fmu.getDirectionalDerivative(unknown_vrs, known_vrs,
                                                               list(seed)))
        except Exception as exc:
            raise self._error("directional derivatives", exc) from None


class Fmi2Plant(Plant):
    """A :class:`Plant` over FMI 2.0 co-simulation (fmpy's FMU2Slave), with input
    derivatives of order 1 and 2."""

    fmi_version = "2.0"
    supports_input_derivatives = True
    _do_step_name = "fmi2DoStep"

    def _binary_path(self) -> Path:
        return fmu_library_path(self._unzip_dir, self.model_description.coSimulation.modelIdentifier,
                                "2.0")

    def _instantiate(self, instance_name: str) -> None:
        from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                               fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE, free)

        description = self.model_description
        try:
            self._fmu = FMU2Slave(guid=description.guid, unzipDirectory=self._unzip_dir,
                                  modelIdentifier=description.coSimulation.modelIdentifier,
                                  instanceName=instance_name)
        except Exception as exc:
            raise PlantError(f"cannot load the binary of {self.path}: {exc}") from None
        # The FMU's own error message goes into the PlantError (one line) instead of
        # fmpy's default logger printing it on stdout.  (fmpy's callback has varargs.)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda env, instance, status, category, message: self._log(status, message))
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = callbacks  # kept alive as long as the instance
        try:
            self._fmu.instantiate(callbacks=callbacks)
        except Exception as exc:
            message = self._failure_message or str(exc)
            self._fmu.freeLibrary()
            raise PlantError(f"{self.path}: fmi2Instantiate failed: {message}",
                             function="fmi2Instantiate") from None
        self._deriv_vr = (c_uint * 2)(self.vr["tau"], self.vr["tau"])
        self._deriv_order = (c_int * 2)(1, 2)
        self._deriv_value = (c_double * 2)()
        self._bind_hot_path()

    def _reset(self) -> None:
        self._fmu.reset()

    def _initialize(self, start_time: float) -> None:
        fmu = self._fmu
        fmu.setupExperiment(startTime=start_time)
        fmu.enterInitializationMode()
        vr, value = self._start_arrays()
        fmu.fmi2SetReal(fmu.component, vr, len(value), value)
        fmu.exitInitializationMode()

    def _bind_hot_path(self) -> None:
        dll = self._fmu.dll
        self._component = self._fmu.component
        self._raw_set_real = _bind(dll, "fmi2SetReal",
                                   (c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double)))
        self._raw_set_derivatives = _bind(
            dll, "fmi2SetRealInputDerivatives",
            (c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int), POINTER(c_double)))
        self._raw_do_step = _bind(dll, "fmi2DoStep", (c_void_p, c_double, c_double, c_int))
        self._raw_get_real = _bind(dll, "fmi2GetReal",
                                   (c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double)))

    def _set_torque(self, rate: float | None, accel: float | None) -> None:
        status = self._raw_set_real(self._component, self._tau_vr, 1, self._tau_value)
        if status >= FIRST_FAILING_STATUS:
            raise _CallFailed("fmi2SetReal", status)
        if rate is not None:
            self._deriv_value[0] = rate
            self._deriv_value[1] = 0.0 if accel is None else accel
            status = self._raw_set_derivatives(self._component, self._deriv_vr, 2,
                                               self._deriv_order, self._deriv_value)
            if status >= FIRST_FAILING_STATUS:
                raise _CallFailed("fmi2SetRealInputDerivatives", status)

    def _do_step(self, time: float, step_size: float) -> None:
        status = self._raw_do_step(self._component, time, step_size, 1)
        if status >= FIRST_FAILING_STATUS:
            raise _CallFailed("fmi2DoStep", status)

    def _get_reals(self, vr, buffer) -> None:
        status = self._raw_get_real(self._component, vr, len(buffer), buffer)
        if status >= FIRST_FAILING_STATUS:
            raise _CallFailed("fmi2GetReal", status)

    def _get_fmu_state(self):
        return self._fmu.getFMUstate()

    def _set_fmu_state(self, state) -> None:
        self._fmu.setFMUstate(state)

    def _free_fmu_state(self, state) -> None:
        self._fmu.freeFMUstate(state)

    def _terminate(self) -> None:
        self._fmu.terminate()

    def _free(self) -> None:
        self._fmu.freeInstance()


class Fmi3Plant(Plant):
    """A :class:`Plant` over FMI 3.0 co-simulation (fmpy's FMU3Slave).

    FMI 3.0 has no input derivatives: ``tau`` is held over each step (zero-order hold), and
    the torque's rate and acceleration given to :meth:`step` are ignored (logged once)."""

    fmi_version = "3.0"
    supports_input_derivatives = False
    _do_step_name = "fmi3DoStep"

    def _binary_path(self) -> Path:
        return fmu_library_path(self._unzip_dir, self.model_description.coSimulation.modelIdentifier,
                                "3.0")

    def _instantiate(self, instance_name: str) -> None:
        from fmpy.fmi3 import FMU3Slave

        description = self.model_description
        try:
            self._fmu = FMU3Slave(guid=description.guid, unzipDirectory=self._unzip_dir,
                                  modelIdentifier=description.coSimulation.modelIdentifier,
                                  instanceName=instance_name)
        except Exception as exc:
            raise PlantError(f"cannot load the binary of {self.path}: {exc}") from None
        try:
            self._fmu.instantiate(
                logMessage=lambda env, status, category, message: self._log(status, message))
        except Exception as exc:
            message = self._failure_message or str(exc)
            self._fmu.freeLibrary()
            raise PlantError(f"{self.path}: fmi3InstantiateCoSimulation failed: {message}",
                             function="fmi3InstantiateCoSimulation") from None
        self._event = c_bool()
        self._terminate_flag = c_bool()
        self._early_return = c_bool()
        self._last_time = c_double()
        self._held_torque_logged = False
        self._bind_hot_path()

    def _reset(self) -> None:
        self._fmu.reset()

    def _initialize(self, start_time: float) -> None:
        fmu = self._fmu
        fmu.enterInitializationMode(startTime=start_time)
        vr, value = self._start_arrays()
        count = len(value)
        fmu.fmi3SetFloat64(fmu.component, vr, count, value, count)
        fmu.exitInitializationMode()

    def _bind_hot_path(self) -> None:
        dll = self._fmu.dll
        self._component = self._fmu.component
        self._raw_set_float64 = _bind(dll, "fmi3SetFloat64", (c_void_p, POINTER(c_uint), c_size_t,
                                                            POINTER(c_double), c_size_t))
        self._raw_get_float64 = _bind(dll, "fmi3GetFloat64", (c_void_p, POINTER(c_uint), c_size_t,
                                                            POINTER(c_double), c_size_t))
        self._raw_do_step = _bind(dll, "fmi3DoStep",
                                  (c_void_p, c_double, c_double, c_bool, POINTER(c_bool),
                                   POINTER(c_bool), POINTER(c_bool), POINTER(c_double)))
        self._step_flags = (byref(self._event), byref(self._terminate_flag),
                            byref(self._early_return), byref(self._last_time))

    def _set_torque(self, rate: float | None, accel: float | None) -> None:
        status = self._raw_set_float64(self._component, self._tau_vr, 1, self._tau_value, 1)
        if status >= FIRST_FAILING_STATUS:
            raise _CallFailed("fmi3SetFloat64", status)
        if (rate is not None and rate != 0.0) or (accel is not None and accel != 0.0):
            self.note_held_torque()

    def note_held_torque(self) -> None:
        """Say once per instance that tau's derivatives are dropped (the native master,
        which steps this plant in C, calls it too)."""
        if not self._held_torque_logged:
            self._held_torque_logged = True
            LOG.info("FMI 3.0 has no input derivatives: tau is held over each communication "
                     "step (zero-order hold) for %s", self.path.name)

    def _do_step(self, time: float, step_size: float) -> None:
        status = self._raw_do_step(self._component, time, step_size, True, *self._step_flags)
        if status >= FIRST_FAILING_STATUS:
            raise _CallFailed("fmi3DoStep", status)
        if self._early_return.value:
            raise PlantError(f"fmi3DoStep returned early at t = {self._last_time.value}",
                             function="fmi3DoStep")

    def _get_reals(self, vr, buffer) -> None:
        status = self._raw_get_float64(self._component, vr, len(buffer), buffer, len(buffer))
        if status >= FIRST_FAILING_STATUS:
            raise _CallFailed("fmi3GetFloat64", status)

    def _get_fmu_state(self):
        return self._fmu.getFMUState()

    def _set_fmu_state(self, state) -> None:
        self._fmu.setFMUState(state)

    def _free_fmu_state(self, state) -> None:
        self._fmu.freeFMUState(state)

    def _terminate(self) -> None:
        self._fmu.terminate()

    def _free(self) -> None:
        self._fmu.freeInstance()
