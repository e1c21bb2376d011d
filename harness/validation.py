"""Input checks shared by the library modules, each raising the caller's own error class.

Every check names the argument and the offending value in one line (the CLI prints
that line as is).  ``error`` is the exception class to raise (ScenarioError,
HarmonicBalanceError, LimitCycleError, ...), so each module keeps its own type.
"""
from __future__ import annotations

import contextlib
import math
import operator
from typing import Iterator

__all__ = ["finite", "positive", "non_negative", "integer", "numerical_failures",
           "finite_or_none", "finite_json", "json_default"]


def finite(value: object, name: str, error: type[Exception]) -> float:
    """``value`` as a float, or ``error`` if it is not a finite real number.

    Booleans and strings are refused (``True`` is not an amplitude, and ``"2"`` is a
    caller's bug, not a number); anything else ``float()`` accepts is taken.
    """
    if not isinstance(value, (bool, str, bytes)):
        try:
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            pass
        else:
            if math.isfinite(number):
                return number
    raise error(f"{name} must be a finite number, got {value!r}")


def positive(value: object, name: str, error: type[Exception], unit: str = "") -> float:
    """A finite number > 0 (``unit`` is only for the message, e.g. ``" rad/s"``)."""
    number = finite(value, name, error)
    if number <= 0.0:
        raise error(f"{name} must be > 0{unit}, got {value!r}")
    return number


def non_negative(value: object, name: str, error: type[Exception], unit: str = "") -> float:
    """A finite number >= 0."""
    number = finite(value, name, error)
    if number < 0.0:
        raise error(f"{name} must be >= 0{unit}, got {value!r}")
    return number


def integer(value: object, name: str, error: type[Exception], minimum: int = 1,
            maximum: int | None = None) -> int:
    """An integer (``operator.index``: int or numpy integer, not bool) >= ``minimum`` (and
    <= ``maximum``, a documented cap of :mod:`harness.defaults`, when given)."""
    if not isinstance(value, bool):
        try:
            number = operator.index(value)  # type: ignore[arg-type]
        except TypeError:
            pass
        else:
            if number >= minimum and (maximum is None or number <= maximum):
                return number
    if maximum is not None:
        raise error(f"{name} must be an integer in [{minimum}, {maximum}], got {value!r}")
    raise error(f"{name} must be an integer >= {minimum}, got {value!r}")


@contextlib.contextmanager
def numerical_failures(error: type[Exception], what: str) -> Iterator[None]:
    """Turn an overflow or a singular/non-finite matrix inside the block into ``error``
    (one line: ``what`` names the inputs), e.g. for an amplitude of 1e300."""
    import numpy as np

    try:
        yield
    except (ArithmeticError, np.linalg.LinAlgError) as exc:
        raise error(f"{what} failed numerically ({type(exc).__name__}: {exc})") from None


def finite_or_none(value: float | None) -> float | None:
    """A float, or None for None/NaN/inf (JSON has no NaN: e.g. a turn that never settles)."""
    if value is None or not math.isfinite(value):
        return None
    return float(value)


def finite_json(value: object) -> object:
    """``value`` with every non-finite float (nested in dicts, lists, tuples) as None."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite_json(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(item) for item in value]
    return value


def json_default(value: object) -> object:
    """``json.dumps(default=...)`` for numpy scalars/arrays, complex numbers and paths."""
    import os

    import numpy as np

    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"cannot write {type(value).__name__} as JSON")
