"""Ctrl-C and SIGTERM that a command cannot lose.

CPython's SIGINT handler raises :class:`KeyboardInterrupt` in whatever Python code the main
thread runs next.  When that code is a finaliser the garbage collector runs (a weakref
callback, a ``__del__``), the exception is printed as "Exception ignored in ..." and dropped:
the command goes on as if no key was pressed, and commits its output.  (Seen in CI: an
interrupted ``sleigh reproduce`` under AddressSanitizer swapped its new folder in and exited 0.)

So the CLI's handlers (:func:`handlers_installed`) record the signal before raising, and
:func:`raise_pending` raises a swallowed one again: before a command commits a whole result
(``reproduce``'s folder swap) and before it reports success (``main``), and at every turn of
the long loops (a sweep's batches, the process pool, ``sleigh run``'s scenarios,
``reproduce``'s tasks), so that it acts within one batch as a Ctrl-C does.  Outside the CLI
(library use, other threads) nothing is installed and :func:`raise_pending` does nothing.
"""
from __future__ import annotations

import contextlib
import signal
import threading
from typing import Any, Iterator

from .errors import Terminated

__all__ = ["handlers_installed", "raise_pending"]

#: The interrupts received since the handlers were installed, first first.
_received: list[type[BaseException]] = []


def _on_sigint(signum: int, frame: Any) -> None:
    _received.append(KeyboardInterrupt)
    raise KeyboardInterrupt()


def _on_sigterm(signum: int, frame: Any) -> None:
    _received.append(Terminated)
    raise Terminated()


def raise_pending() -> None:
    """Raise the first interrupt received under :func:`handlers_installed` (again, if it was
    raised once and swallowed); nothing if none came."""
    if _received:
        raise _received[0]()


@contextlib.contextmanager
def handlers_installed() -> Iterator[None]:
    """SIGINT raises :class:`KeyboardInterrupt` and SIGTERM :class:`~harness.errors.Terminated`
    (exit statuses 130 and 143), each recorded for :func:`raise_pending`; the previous handlers
    come back at the end.  Main thread only; a signal that is ignored (``SIG_IGN``, as under
    ``nohup``) stays ignored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    previous = {}
    for signum, handler in ((signal.SIGINT, _on_sigint), (signal.SIGTERM, _on_sigterm)):
        if signal.getsignal(signum) is signal.SIG_IGN:
            continue
        previous[signum] = signal.signal(signum, handler)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _received.clear()
