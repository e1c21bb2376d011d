"""Atomic file writes: every file a command writes goes to a temporary name in the same
folder, is flushed and fsynced, then renamed over its final name (``os.replace``), so a
reader (or the next command) sees either the old complete file or the new complete file,
never a truncated one.

* :func:`atomic_path` -- a context manager yielding the temporary path to write (by any
  writer: ``numpy.savetxt``, ``matplotlib``'s ``savefig``, ``open``); renamed on success,
  removed on any exception (KeyboardInterrupt included).
* :func:`atomic_write_text`, :func:`atomic_write_bytes` -- one call each.
* :func:`atomic_paths` -- several files committed together: all are written to temporary
  names first, then renamed one after the other with SIGINT and SIGTERM held back (deferred,
  delivered right after), so an interrupted command leaves the earlier complete set.

Temporary names are ``.NAME.XXXXXXXX.tmp`` (hidden, unique per writer: two processes
writing the same file never share a temporary).
"""
from __future__ import annotations

import contextlib
import os
import signal
import tempfile
import threading
from pathlib import Path
from typing import Iterator, Sequence

__all__ = ["signals_held", "atomic_path", "atomic_paths", "atomic_write_text", "atomic_write_bytes",
           "TEMPORARY_SUFFIX", "is_temporary", "temporary_name_bytes"]

TEMPORARY_SUFFIX = ".tmp"
_HELD_SIGNALS = {signal.SIGINT, signal.SIGTERM}


#: Characters of the random part of a temporary name (``tempfile``'s).
_RANDOM_CHARACTERS = 8


def temporary_name_bytes(name: str) -> int:
    """The length in bytes of the temporary name under which a file ``name`` is written."""
    return len(os.fsencode(name)) + len("..") + _RANDOM_CHARACTERS + len(TEMPORARY_SUFFIX)


def is_temporary(name: str) -> bool:
    """Whether a file name is one of this module's temporaries."""
    return name.startswith(".") and name.endswith(TEMPORARY_SUFFIX)


def _temporary(path: Path) -> Path:
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=TEMPORARY_SUFFIX, dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(name, 0o666 & ~umask)  # as open() would create it, not mkstemp's 0600
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(name)
        raise
    return Path(name)


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems cannot fsync a folder; the rename is still atomic
    finally:
        os.close(fd)


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM deferred in the block: their Python handlers are replaced by one that
    records the signal, and the first one recorded is handed to the previous handler when the
    block ends (main thread only; an ignored signal stays ignored).

    Blocking the signals with ``pthread_sigmask`` is not enough: the kernel then delivers a
    signal sent to the process to another thread (numpy's BLAS threads), and Python raises it
    in the main thread all the same."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []

    def defer(signum, frame):
        caught.append(signum)

    previous = {}
    for signum in _HELD_SIGNALS:
        handler = signal.getsignal(signum)
        if handler in (signal.SIG_IGN, None):
            continue  # ignored, or set outside Python: left alone
        previous[signum] = handler
        signal.signal(signum, defer)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if caught:
            signum = caught[0]
            handler = previous[signum]
            if callable(handler):
                handler(signum, None)
            else:  # SIG_DFL: what the signal would have done
                os.kill(os.getpid(), signum)


@contextlib.contextmanager
def atomic_paths(paths: Sequence[Path | str]) -> Iterator[list[Path]]:
    """Temporary paths (same folders, in order) to write ``paths`` to; when the block ends
    normally each is fsynced and all are renamed over ``paths`` with SIGINT/SIGTERM held;
    when it raises, every temporary is removed and no file of ``paths`` changes."""
    finals = [Path(p) for p in paths]
    temporaries: list[Path] = []
    try:
        # Held while they are created: a signal between mkstemp and the append would
        # otherwise leave a temporary that no handler knows of.
        with signals_held():
            for final in finals:
                temporaries.append(_temporary(final))
        yield list(temporaries)
        for temporary in temporaries:
            _fsync(temporary)
        with signals_held():
            for temporary, final in zip(temporaries, finals):
                os.replace(temporary, final)
        for folder in {final.parent for final in finals}:
            _fsync_folder(folder)
    except BaseException:
        for temporary in temporaries:
            with contextlib.suppress(OSError):
                temporary.unlink()
        raise


@contextlib.contextmanager
def atomic_path(path: Path | str) -> Iterator[Path]:
    """A temporary path beside ``path`` to write; renamed over ``path`` if the block ends
    normally, removed if it raises."""
    with atomic_paths([path]) as (temporary,):
        yield temporary


def atomic_write_bytes(path: Path | str, data: bytes) -> Path:
    """``data`` into ``path`` atomically; returns ``path``."""
    with atomic_path(path) as temporary:
        with open(temporary, "wb") as stream:
            stream.write(data)
    return Path(path)


def atomic_write_text(path: Path | str, text: str, encoding: str = "utf-8") -> Path:
    """``text`` into ``path`` atomically; returns ``path``."""
    return atomic_write_bytes(path, text.encode(encoding))
