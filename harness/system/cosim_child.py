"""The child process of :func:`harness.system.masters.run_libcosim`:
``python -m harness.system.cosim_child SSP STEP RESULT``.

Runs libcosim on the archive ``SSP`` (already checked by the parent) with the step ``STEP``
[s] and writes ``("run", SystemRun)``, ``("error", one-line message)`` or
``("unavailable", one-line message)`` (libcosimpy does not import) to ``RESULT``
(pickled, written to a temporary name and renamed).  If libcosim aborts, nothing is
written and the parent reports the death.  The child dies with its parent (Linux
PR_SET_PDEATHSIG), so a parent killed with SIGKILL leaves no libcosim running."""
from __future__ import annotations

import importlib
import os
import pickle
import signal
import sys


def _die_with_parent() -> None:
    if sys.platform.startswith("linux"):
        import ctypes

        PR_SET_PDEATHSIG = 1
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):
            pass


def main(argv: list[str]) -> int:
    parent = os.getppid()
    _die_with_parent()
    if os.getppid() != parent:  # the parent died before the request took effect
        return 1
    ssp, step, result = argv
    from ..errors import HarnessError
    from .masters import run_libcosim_here

    try:
        importlib.import_module("libcosimpy.CosimExecution")  # failing: "unavailable"
    except ImportError as exc:
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        outcome = ("unavailable", f"libcosimpy cannot be imported ({type(exc).__name__}: "
                                  f"{detail})")
    else:
        outcome = None
    try:
        if outcome is None:
            outcome = ("run", run_libcosim_here(ssp, float(step)))
    except HarnessError as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        outcome = ("error", message)
    partial = f"{result}.partial"
    with open(partial, "wb") as stream:
        pickle.dump(outcome, stream)
    os.replace(partial, result)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
