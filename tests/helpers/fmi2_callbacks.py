"""fmpy FMI 2.0 callbacks that record what an FMU logs: ``(status, category, message)``."""
from __future__ import annotations

from fmpy.fmi2 import (calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)


def recording_callbacks(log: list) -> fmi2CallbackFunctions:
    """Callbacks with fmpy's calloc/free whose logger appends to ``log``.  Keep the returned
    structure alive as long as the instance: it owns the ctypes function objects."""
    def logger(env, instance_name, status, category, message):
        log.append((int(status), category.decode(), message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    return callbacks
