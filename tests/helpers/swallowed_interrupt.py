"""``sleigh`` with a Ctrl-C that lands in a finaliser: ``python swallowed_interrupt.py
GLOB[@LINES] ARGS...`` runs ``sleigh ARGS`` in this process, and once a file matches ``GLOB``
(relative to the current folder; with ``@LINES``, once it has that many lines) the next garbage
collection sends SIGINT to the process from inside a ``__del__``.

Python's SIGINT handler then raises KeyboardInterrupt inside that finaliser, where it is
printed as "Exception ignored in ..." and dropped: what happened in CI when a real Ctrl-C
came while the collector ran a weakref callback."""
from __future__ import annotations

import glob
import signal
import sys
import threading

from harness.cli.main import main


class _InterruptWhenFound:
    """Garbage that only the cycle collector frees (it refers to itself); until ``GLOB``
    matches, each finalisation leaves a new one behind for the next collection."""

    def __init__(self, pattern: str) -> None:
        self.pattern = pattern
        self.cycle = self

    def _found(self) -> bool:
        pattern, _, lines = self.pattern.partition("@")
        for name in glob.glob(pattern):
            try:
                with open(name, "rb") as file:
                    if file.read().count(b"\n") >= int(lines or 0):
                        return True
            except OSError:  # renamed meanwhile
                pass
        return False

    def __del__(self) -> None:
        # Python runs signal handlers in the main thread only: collected in another thread
        # (the process pool's), the handler would run later, outside any finaliser.
        if threading.current_thread() is threading.main_thread() and self._found():
            signal.raise_signal(signal.SIGINT)  # its handler runs here, inside __del__
        else:
            _InterruptWhenFound(self.pattern)


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal's foreground job
    _InterruptWhenFound(sys.argv[1])
    sys.exit(main(sys.argv[2:]))
