"""The harness's exceptions: one base class, :class:`HarnessError`, which the CLI catches.

Every message is one line naming the bad value or the failing call, so that the CLI can
print it as is (``sleigh CMD: error: MESSAGE``, exit status 2).  The input errors also
derive from :class:`ValueError`, so code that caught the old per-module classes as
``ValueError`` keeps working.
"""
from __future__ import annotations

import functools
import os
from typing import Callable, TypeVar

__all__ = ["HarnessError", "InputError", "PlantError", "SolverError", "OutputError", "SspError",
           "RegressionError", "HarmonicBalanceError", "FeedforwardError", "LimitCycleError",
           "ScenarioError", "SweepError", "PathError", "PlanError", "ControllerError", "reports_os_errors", "INTERRUPTS"]
# Terminated (below) is importable but not listed: it is an interrupt, not an error of the
# harness (every class listed here derives from HarnessError).


class HarnessError(Exception):
    """Base of every error the harness raises on purpose; the message is one line."""


class InputError(HarnessError, ValueError):
    """An argument, option or file content that the harness refuses (the message names it)."""


class SolverError(HarnessError, ArithmeticError):
    """A numerical method that did not converge or overflowed for valid input."""


class OutputError(HarnessError, OSError):
    """A file or folder that cannot be read or written (the message names the path)."""


class PlantError(HarnessError, RuntimeError):
    """The FMU cannot be loaded, or one of its functions failed.

    Attributes:
        function: the FMI function that failed (e.g. ``"fmi2DoStep"``), or None when the
            problem was found before calling the FMU (a missing file, a wrong variable).
        status: the FMI status it returned (``"Discard"``, ``"Error"``, ``"Fatal"``), or None.
    """

    def __init__(self, message: str, function: str | None = None,
                 status: str | None = None) -> None:
        super().__init__(message)
        self.function = function
        self.status = status


class RegressionError(HarnessError):
    """A missing or malformed regression reference or tolerance file."""


class ControllerError(InputError):
    """A controller that does not follow the :class:`~harness.control.Controller` protocol
    or returned an unusable command (non-finite torque)."""


class HarmonicBalanceError(InputError):
    """Invalid input to, or failure of, the harmonic-balance solve (paper Section 4)."""


class FeedforwardError(InputError):
    """Invalid target or unreachable v_net of the feedforward (paper Section 5)."""


class LimitCycleError(InputError):
    """Invalid input to the limit-cycle computation (one line naming the bad value)."""


class PathError(InputError):
    """Invalid reference path (points, radius, direction) or turning-orbit request (issue 19)."""


class PlanError(InputError):
    """A motion plan that cannot be made: bad input, or infeasible (the start or goal inside
    an obstacle's clearance, no path within the time limit)."""


class ScenarioError(InputError):
    """Invalid scenario input (bad number, inconsistent times)."""


class SweepError(InputError):
    """Invalid sweep input (SPEC, Omega, scheduler, CSV) or a failed sweep."""


class Terminated(BaseException):
    """Raised in the main thread by SIGTERM (the CLI's handler), so that cleanup (saving a
    sweep's rows, stopping its workers, removing unpacked FMUs) runs as for Ctrl-C."""


#: The exceptions that stop a command from outside (Ctrl-C, SIGTERM): code that turns a
#: user's code's BaseException into a one-line error lets these through.
INTERRUPTS = (KeyboardInterrupt, Terminated)


F = TypeVar("F", bound=Callable)


def reports_os_errors(function: F) -> F:
    """Decorator: an :class:`OSError` raised inside ``function`` (a folder that cannot be
    created, a file that cannot be written) becomes an :class:`OutputError` naming the path."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except HarnessError:
            raise
        except OSError as exc:
            where = exc.filename if exc.filename is not None else ""
            reason = exc.strerror or str(exc) or type(exc).__name__
            what = f"{os.fsdecode(where)}: " if where != "" else ""
            raise OutputError(f"{what}{reason}") from None

    return wrapper  # type: ignore[return-value]


class SspError(HarnessError, RuntimeError):
    """An SSP system that cannot be read, written or run (bad archive, missing component,
    a component FMU's failure, an unavailable master); the message names it."""


class NativeMasterError(HarnessError, RuntimeError):
    """The native master (:mod:`harness.native`) cannot run: its library or the controller
    FMU missing or unloadable, or the controller FMU failing (a plant failure is a
    :class:`PlantError`); the message names the call."""
