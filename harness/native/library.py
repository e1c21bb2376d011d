"""Finding and loading the harness's native libraries (the master, the shooting kernel):
``$VARIABLE`` or the library packaged in ``harness/data/``, loaded once per path after the
checks of :func:`harness.fmu.binary.check_library`, its ABI number compared with the
binding's."""
from __future__ import annotations

import os
import sys
from ctypes import CDLL, c_int
from importlib import resources
from pathlib import Path
from typing import Any

from ..fmu.binary import check_library

__all__ = ["packaged_library", "load_checked"]

_LOADED: dict[str, Any] = {}


def packaged_library(stem: str, variable: str) -> Path:
    """``$variable``, else ``harness/data/<stem>.so`` (``.dll``, ``.dylib``)."""
    override = os.environ.get(variable)
    if override:
        return Path(override)
    extension = ".dll" if sys.platform == "win32" else (
        ".dylib" if sys.platform == "darwin" else ".so")
    return Path(str(resources.files("harness") / "data" / (stem + extension)))


def load_checked(path: Path, what: str, abi_symbol: str, abi: int, error: type[Exception],
                 symbols: tuple[str, ...]) -> tuple[Any, bool]:
    """(the CDLL of ``path``, whether it was loaded just now: set the argtypes then), or
    ``error`` naming ``what`` when it is missing, unloadable, lacks a symbol of ``symbols``
    or reports another ABI than ``abi``."""
    key = str(path)
    if key in _LOADED:
        return _LOADED[key], False
    if not path.is_file():
        raise error(f"{what} is missing: {path} (run ./build.sh)")
    check_library(path, error)
    try:
        library = CDLL(key)
        function = getattr(library, abi_symbol)
        for name in symbols:
            getattr(library, name)
    except (OSError, AttributeError) as exc:
        raise error(f"cannot load {what} {path}: {exc}") from None
    function.restype = c_int
    function.argtypes = []
    if function() != abi:
        raise error(f"{path} has ABI {function()}, the binding needs {abi} (rebuild with ./build.sh)")
    _LOADED[key] = library
    return library, True
