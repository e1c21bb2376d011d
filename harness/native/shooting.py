"""The ctypes binding of the shooting kernel (``shooting.c``): the limit cycle's period maps
and sampled periods through the FMU in one C call each, and a grid point's whole warm Newton
(:meth:`ShootingKernel.warm_newton`, ``sleigh_shooting_warm_newton``) in one call, and the
converged cycle's sampled period with its measures (:meth:`ShootingKernel.measured_period`,
``sleigh_shooting_measured_period``) in one call.

:func:`shooting_kernel` gives the :class:`ShootingKernel` of an FMI 2.0
:class:`~harness.fmu.plant.Plant` (one per plant, made on first use), or None when the
library is not there (``$SLEIGH_SHOOTING_LIB`` or ``harness/data/sleigh_shooting.so``) or
the plant is not FMI 2.0: :mod:`harness.analysis.limit_cycle` then keeps its pure-Python
path.  Both make the same FMI calls with the same arguments (reset, set-up, the start values
of :meth:`Plant.start_values`, one ``fmi2DoStep`` per period or per sample interval, the
same time arithmetic), so their answers are the same numbers.

The C side is handed the FMI function pointers of the library fmpy loaded and the
component, so nothing is loaded twice; the plant's ``time`` and its initialised flag are
updated after each call, so Python calls on the plant may follow.
"""
from __future__ import annotations

import math
from ctypes import POINTER, Structure, c_double, c_int, c_size_t, c_uint, c_void_p, cast
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from .. import defaults
from .library import load_checked, packaged_library
from ..errors import PlantError
from ..fmu.plant import SENSITIVITY_NAMES, STATE_NAMES, ForcingSpec, Plant

__all__ = ["ShootingKernel", "shooting_kernel", "default_shooting_library", "ABI", "WarmSettings",
           "WarmResult", "CYCLE_MEASURES", "cycle_measures"]

ABI = 4
BAD_ARGUMENT = -1
CALL_NAMES = ("fmi2Reset", "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2SetReal",
              "fmi2ExitInitializationMode", "fmi2DoStep", "fmi2GetReal")
STATUS_NAMES = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
_FUNCTIONS = ("fmi2Reset", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
              "fmi2ExitInitializationMode", "fmi2SetReal", "fmi2GetReal", "fmi2DoStep")
#: The calls of a run's start (SleighShootingCall 0 .. 4): Plant.reset's.
_START_CALLS = (0, 1, 2, 3, 4)
#: Index of ``u`` in the start values (``START_NAMES + STATE_NAMES``); ``omega`` follows.
_U_START = 10


class _Api(Structure):
    """SleighShootingApi: the FMI 2.0 entry points of the plant instance."""
    _fields_ = [("reset", c_void_p), ("setup_experiment", c_void_p),
                ("enter_initialization_mode", c_void_p), ("exit_initialization_mode", c_void_p),
                ("set_real", c_void_p), ("get_real", c_void_p), ("do_step", c_void_p)]


class _Failure(Structure):
    _fields_ = [("status", c_int), ("call", c_int), ("run", c_size_t),
                ("completed_steps", c_size_t), ("failed_runs", c_size_t), ("time", c_double)]


class WarmSettings(Structure):
    """SleighWarmSettings: the warm Newton's constants and resolution test."""
    _fields_ = [("tol", c_double), ("polish_floor", c_double),
                ("polish_factor", c_double), ("divergence_factor", c_double),
                ("max_step_relative", c_double),
                ("residual_scale_floor", c_double), ("resolution_limit", c_double),
                ("forced_scale", c_double), ("max_iterations", c_int),
                ("polish_iterations", c_int), ("check_resolution", c_int)]


class WarmResult(Structure):
    """SleighWarmResult: where the warm Newton ended (see shooting.h)."""
    _fields_ = [("state", c_double * 2), ("image", c_double * 2), ("residual", c_double),
                ("monodromy", c_double * 4),
                ("has_monodromy", c_int), ("reached_tol", c_int), ("iterations", c_int),
                ("periods", c_size_t)]


def default_shooting_library() -> Path:
    """``$SLEIGH_SHOOTING_LIB``, else the library packaged in ``harness/data/``."""
    return packaged_library(defaults.SHOOTING_LIBRARY_STEM,
                            defaults.SHOOTING_LIBRARY_ENVIRONMENT_VARIABLE)


def _load(path: Path) -> Any:
    library, new = load_checked(path, "the shooting kernel", "sleigh_shooting_abi", ABI,
                                PlantError, ("sleigh_shooting_run", "sleigh_shooting_warm_newton",
                                             "sleigh_shooting_measured_period",
                                             "sleigh_cycle_measures",
                                             "sleigh_cycle_measures_workspace"))
    if new:
        run, warm = library.sleigh_shooting_run, library.sleigh_shooting_warm_newton
        run.restype = c_int
        run.argtypes = [POINTER(_Api), c_void_p, c_int, c_void_p, c_size_t, c_void_p, c_size_t,
                        c_void_p, c_double, c_size_t, c_void_p, c_size_t, c_int, c_void_p,
                        POINTER(_Failure)]
        warm.restype = c_int
        warm.argtypes = [POINTER(_Api), c_void_p, c_int, c_void_p, c_size_t, c_void_p, c_size_t,
                         c_void_p, c_double, c_void_p, POINTER(WarmSettings),
                         POINTER(WarmResult), POINTER(_Failure)]
        measured = library.sleigh_shooting_measured_period
        measured.restype = c_int
        measured.argtypes = [POINTER(_Api), c_void_p, c_int, c_void_p, c_size_t, c_void_p,
                             c_void_p, c_size_t, c_void_p, c_size_t, c_size_t, c_double,
                             c_void_p, c_size_t, c_void_p, POINTER(_Failure)]
        measures = library.sleigh_cycle_measures
        measures.restype = c_int
        measures.argtypes = [c_void_p, c_size_t, c_size_t, c_size_t, c_double, c_void_p,
                             c_size_t, c_void_p]
        library.sleigh_cycle_measures_workspace.restype = c_size_t
        library.sleigh_cycle_measures_workspace.argtypes = [c_size_t, c_size_t]
    return library


#: The values of sleigh_cycle_measures, in order (SLEIGH_CYCLE_MEASURES).
CYCLE_MEASURES = ("u0", "C_u", "C_w", "mean_heading", "displacement_x", "displacement_y",
                  "heading_change")


def _power_of_two(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


def cycle_measures(library: Any, rows: NDArray[np.float64], factor: int,
                   resolved_fraction: float,
                   workspace: NDArray[np.float64] | None = None) -> NDArray[np.float64] | None:
    """``sleigh_cycle_measures`` of the samples ``rows`` (``(n + 1, width)``: u, omega,
    theta, x, y first): the values of :data:`CYCLE_MEASURES`; None where the kernel does not
    measure (``n`` or ``factor`` not a power of two, ``n < 8``: the caller's numpy path)."""
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    count, width = rows.shape
    if not (_power_of_two(count - 1) and _power_of_two(factor)):
        return None
    size = int(library.sleigh_cycle_measures_workspace(count, factor))
    if size == 0:
        return None
    if workspace is None or workspace.size < size:
        workspace = np.zeros(size)
    out = np.empty(len(CYCLE_MEASURES))
    status = library.sleigh_cycle_measures(rows.ctypes.data, count, width, factor,
                                           float(resolved_fraction), workspace.ctypes.data,
                                           workspace.size, out.ctypes.data)
    return None if status != 0 else out


class ShootingKernel:
    """The kernel bound to one FMI 2.0 plant (see :func:`shooting_kernel`)."""

    def __init__(self, plant: Plant, library: Any) -> None:
        self.plant = plant
        dll = plant._fmu.dll
        try:
            self._api = _Api(*[cast(dll[name], c_void_p).value for name in _FUNCTIONS])
        except AttributeError as exc:
            raise PlantError(f"the FMU's binary lacks an FMI 2.0 function: {exc}") from None
        self._run = library.sleigh_shooting_run
        self._warm = library.sleigh_shooting_warm_newton
        self._library = library
        self._measured = library.sleigh_shooting_measured_period
        #: sleigh_shooting_measured_period's workspace (its FFT twiddles kept between calls).
        self._workspace = np.zeros(0)
        #: sleigh_cycle_measures_workspace's sizes, by (samples + 1, factor).
        self._workspace_sizes: dict[tuple[int, int], int] = {}
        # The buffers a sweep point passes (reused, their addresses kept: a numpy array's
        # .ctypes costs ~2 us, a few percent of a point's Python): the warm Newton's start
        # values (the template and the sensitivities' switch) and guess, the sampled
        # period's start values and measures.
        self._warm_starts = np.empty(0)
        self._guess_state = np.empty(2)
        self._guess_state_at = self._guess_state.ctypes.data
        self._measured_starts = np.empty(0)
        self._measures = np.empty(len(CYCLE_MEASURES))
        self._measures_at = self._measures.ctypes.data
        self._warm_result = WarmResult()
        self._component = plant._fmu.component
        self._start_vr = plant._start_vr
        self._start_count = len(plant._start_vr)
        self._state_vr = plant._state_vr
        self._uw_vr = (c_uint * 2)(plant.vr["u"], plant.vr["omega"])
        #: What the measures read of each sample: u, omega, theta, x, y (no phi, phi_dot).
        self._measured_vr = (c_uint * 5)(*[plant.vr[n] for n in STATE_NAMES[:5]])
        #: The warm Newton's period maps: the start values with the FMU's sensitivities on,
        #: reading u, omega and the monodromy (None: the FMU has no sensitivities).
        self.has_sensitivities = bool(plant.has_sensitivities)
        if self.has_sensitivities:
            self._warm_start_vr = plant._sensitive_start_vr
            self._map_vr = (c_uint * 6)(plant.vr["u"], plant.vr["omega"],
                                        *[plant.vr[n] for n in SENSITIVITY_NAMES])
        self._failure = _Failure()

    def template(self, forcing: ForcingSpec) -> NDArray[np.float64]:
        """The start values of :meth:`Plant.reset` under ``forcing``, from rest."""
        return np.array(self.plant.start_values(None, forcing), dtype=np.float64)

    def _call(self, starts: NDArray[np.float64], runs: int, times: NDArray[np.float64] | None,
              step: float, count: int, read_vr: Any, record_all: bool,
              rows: NDArray[np.float64], start_vr: Any = None) -> _Failure:
        plant = self.plant
        plant._check_open()
        failure = self._failure
        start_vr = self._start_vr if start_vr is None else start_vr
        status = self._run(self._api, self._component, 1 if plant._initialized else 0,
                           start_vr, len(start_vr), starts.ctypes.data, runs,
                           None if times is None else times.ctypes.data, step, count,
                           read_vr, len(read_vr), 1 if record_all else 0, rows.ctypes.data,
                           failure)
        if status == BAD_ARGUMENT:
            raise PlantError(f"the shooting kernel refused its arguments ({runs} runs of "
                             f"{count} points, step {step!r})")
        plant._initialized = True
        plant.time = float(failure.time)
        return failure

    def _error(self, failure: _Failure, times: NDArray[np.float64] | None,
               step: float) -> PlantError:
        """The PlantError the Python path raises for the first failing call of ``failure``
        (the FMU's logged message in it)."""
        plant = self.plant
        call = (CALL_NAMES[failure.call] if 0 <= failure.call < len(CALL_NAMES)
                else f"call {failure.call}")
        status = (STATUS_NAMES[failure.status] if 0 <= failure.status < len(STATUS_NAMES)
                  else str(failure.status))
        message, plant._failure_message = plant._failure_message, None
        detail = message or f"{call} returned {status}"
        if call == "fmi2DoStep":
            k = int(failure.completed_steps) + 1
            size = float(times[k]) - failure.time if times is not None else step
            return PlantError(f"fmi2DoStep from t = {failure.time} by {size} failed: {detail}",
                              function=call, status=status)
        if call == "fmi2GetReal":
            return PlantError(f"reading the outputs at t = {failure.time}: {detail}",
                              function=call, status=status)
        return PlantError(f"the FMU rejected its start values: {detail}", function=call,
                          status=status)

    def period_maps(self, template: NDArray[np.float64], states: NDArray[np.float64],
                    period: float, periods: int = 1, strict_start: bool = False
                    ) -> tuple[NDArray[np.float64], list[int]]:
        """``(u, w)`` after ``periods`` periods (one ``fmi2DoStep`` each) from each row of
        ``states`` at forcing phase 0: ``(images (n, 2), completed steps per run)`` (the
        count exact for the first failing run; ``periods`` for the others).  A run whose FMI
        call failed is NaN (the FMU's message dropped, as the Python path's ``PlantError`` is
        caught there); with ``strict_start`` a failing start (reset, set-up, start values)
        raises that PlantError instead, as the Python path's ``Plant.reset`` does."""
        states = np.asarray(states, dtype=np.float64).reshape(-1, 2)
        runs = states.shape[0]
        starts = np.repeat(template[None, :], runs, axis=0)
        starts[:, _U_START:_U_START + 2] = states
        images = np.empty((runs, 2))
        failure = self._call(starts, runs, None, float(period), periods + 1, self._uw_vr, False, images)
        completed = [periods] * runs
        if failure.failed_runs:
            if strict_start and failure.call in _START_CALLS:
                raise self._error(failure, None, float(period))
            self.plant._failure_message = None
            completed[int(failure.run)] = int(failure.completed_steps)
        return images, completed

    def map_with_monodromy(self, template: NDArray[np.float64], state: NDArray[np.float64],
                           period: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(P(state), dP/dx at state)``: one period as :meth:`period_maps` makes it, with the
        FMU's sensitivities on (NaN when an FMI call fails, its message dropped).  Only for a
        plant with sensitivities (:attr:`has_sensitivities`)."""
        if not self.has_sensitivities:
            raise PlantError(f"{self.plant.path} has no sensitivities")
        starts = np.append(np.asarray(template, dtype=np.float64), 1.0)  # sensitivities = 1
        starts[_U_START:_U_START + 2] = np.asarray(state, dtype=np.float64).reshape(2)
        read = np.empty(6)
        failure = self._call(starts, 1, None, float(period), 2, self._map_vr, False, read,
                             start_vr=self._warm_start_vr)
        if failure.failed_runs:
            self.plant._failure_message = None
        return read[:2].copy(), read[2:].reshape(2, 2).copy()

    def warm_newton(self, template: NDArray[np.float64], period: float,
                    guess_state: NDArray[np.float64], settings: WarmSettings) -> WarmResult:
        """The warm Newton of :func:`harness.analysis.limit_cycle._warm_newton` in one C call
        (every period map a run as :meth:`period_maps` makes it, with the FMU's sensitivities
        on; a failing one is NaN, its message dropped, as there).  Only for a plant with
        sensitivities (:attr:`has_sensitivities`)."""
        plant = self.plant
        plant._check_open()
        if not self.has_sensitivities:
            raise PlantError(f"{plant.path} has no sensitivities: no warm Newton in the kernel")
        starts = self._warm_starts
        if starts.size != len(template) + 1:
            starts = self._warm_starts = np.empty(len(template) + 1)
            self._warm_starts_at = starts.ctypes.data
        starts[:-1] = template
        starts[-1] = 1.0  # sensitivities = 1
        state = self._guess_state
        state[0], state[1] = guess_state[0], guess_state[1]
        result, failure = self._warm_result, self._failure
        status = self._warm(self._api, self._component, 1 if plant._initialized else 0,
                            self._warm_start_vr, len(self._warm_start_vr), self._warm_starts_at,
                            _U_START, self._map_vr, float(period), self._guess_state_at,
                            settings, result, failure)
        if status == BAD_ARGUMENT:
            raise PlantError(f"the shooting kernel refused the warm Newton's arguments (period {period!r})")
        plant._initialized = True
        plant.time = float(failure.time)
        if failure.failed_runs:
            plant._failure_message = None
        return result

    def measured_period(self, template: NDArray[np.float64], state: Sequence[float],
                        times: NDArray[np.float64], factor: int,
                        resolved_fraction: float) -> NDArray[np.float64] | None:
        """:meth:`sample` at ``times`` and the measures of those samples (the values of
        :data:`CYCLE_MEASURES`, as :func:`cycle_measures` gives them) in one C call; None,
        with no FMI call, where the kernel does not measure (``len(times) - 1`` or ``factor``
        not a power of two: the caller samples and measures in numpy).  A failing FMI call
        raises the PlantError :meth:`sample` raises."""
        count = int(times.size)
        if not (_power_of_two(count - 1) and _power_of_two(factor)):
            return None
        own = self._workspace_sizes.get((count, factor))
        if own is None:
            own = self._workspace_sizes[count, factor] = int(
                self._library.sleigh_cycle_measures_workspace(count, factor))
        if own == 0:
            return None
        need = own + count * len(self._measured_vr)
        if self._workspace.size < need:
            self._workspace = np.zeros(need)
            self._workspace_at = self._workspace.ctypes.data
        plant = self.plant
        plant._check_open()
        starts = self._measured_starts
        if starts.size != len(template):
            starts = self._measured_starts = np.empty(len(template))
            self._measured_starts_at = starts.ctypes.data
        starts[:] = template
        starts[_U_START] = float(state[0])
        starts[_U_START + 1] = float(state[1])
        times = np.ascontiguousarray(times, dtype=np.float64)
        failure, out = self._failure, self._measures
        status = self._measured(self._api, self._component, 1 if plant._initialized else 0,
                                self._start_vr, self._start_count, self._measured_starts_at,
                                times.ctypes.data, count, self._measured_vr,
                                len(self._measured_vr),
                                factor, float(resolved_fraction), self._workspace_at,
                                self._workspace.size, self._measures_at, failure)
        if status == BAD_ARGUMENT and not failure.failed_runs:
            raise PlantError(f"the shooting kernel refused the sampled period's arguments "
                             f"({count} samples, factor {factor})")
        plant._initialized = True
        plant.time = float(failure.time)
        if failure.failed_runs:
            raise self._error(failure, times, math.nan)
        return out.copy()

    def sample(self, template: NDArray[np.float64], state: Sequence[float],
               times: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`Plant.reset` at ``(u, w) = state`` and :meth:`Plant.sample` at ``times``
        (``times[0]`` the start time 0): rows ``(len(times), 7)`` of the states; a failing FMI
        call raises the PlantError the Python path raises."""
        starts = template.copy()[None, :]
        starts[0, _U_START:_U_START + 2] = (float(state[0]), float(state[1]))
        times = np.ascontiguousarray(times, dtype=np.float64)
        rows = np.empty((times.size, len(STATE_NAMES)))
        failure = self._call(starts, 1, times, math.nan, times.size, self._state_vr, True, rows)
        if failure.failed_runs:
            raise self._error(failure, times, math.nan)
        return rows


def shooting_kernel(plant: Plant) -> ShootingKernel | None:
    """The kernel of ``plant`` (made once per plant), or None: not an FMI 2.0 plant, or no
    library (the pure-Python path).  A library that is there but cannot be loaded raises
    PlantError (never a silent fallback)."""
    kernel = getattr(plant, "_shooting_kernel", False)
    if kernel is not False:
        return kernel
    kernel = None
    if getattr(plant, "fmi_version", "") == "2.0" and hasattr(plant, "_fmu"):
        path = default_shooting_library()
        if path.is_file():
            kernel = ShootingKernel(plant, _load(path))
    plant._shooting_kernel = kernel
    return kernel
