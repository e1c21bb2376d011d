"""The end of an fmpy FMI 2.0 instance, written once for the slaves the harness steps
itself (:class:`harness.system.slave.Fmi2Slave`, :class:`harness.native.master.ControllerFmu`)."""
from __future__ import annotations

from typing import Any

__all__ = ["release_fmi2_instance"]


def release_fmi2_instance(fmu: Any, *, terminate: bool) -> None:
    """``fmi2Terminate`` (when ``terminate``), ``fmi2FreeInstance``, then unload the library.

    A failing terminate is ignored: after a failed or discarded step freeing is all that is
    left to do; so is a failing unload (the instance is already gone).
    """
    if terminate:
        try:
            fmu.terminate()
        except Exception:
            pass
    fmu.freeInstance()
    try:
        fmu.freeLibrary()
    except Exception:
        pass
