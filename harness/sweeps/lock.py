"""One sweep per CSV at a time (:mod:`harness.sweeps.storage`): ``P.lock`` held with an
exclusive, non-blocking ``flock`` by the running sweep, holding the holder's pid, host,
start time and command line (JSON), and removed when it ends.  The kernel releases an
``flock`` when its holder dies, so a lock file left by a killed sweep is *stale*: the next
sweep takes it over (and says so in the log)."""
from __future__ import annotations

import datetime
import errno
import fcntl
import json
import logging
import os
import socket
import sys
from pathlib import Path

from ..errors import SweepError

__all__ = ["SweepLock", "lock_path"]

LOG = logging.getLogger("harness")


def lock_path(csv_path: Path) -> Path:
    return csv_path.with_name(csv_path.name + ".lock")


def _holder(text: str) -> str:
    try:
        info = json.loads(text)
        return f"pid {info['pid']} on {info['host']}, since {info['started']}"
    except (json.JSONDecodeError, KeyError, TypeError):
        return "an unknown process"


class SweepLock:
    """One sweep per CSV at a time: ``flock`` on ``P.lock`` holding the holder's pid."""

    def __init__(self, csv_path: Path) -> None:
        self.path = lock_path(csv_path)
        self._fd: int | None = None

    def __enter__(self) -> "SweepLock":
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise
                try:
                    text = self.path.read_text()
                except OSError:
                    text = ""
                raise SweepError(f"{self.path.parent} is in use by another sweep ({_holder(text)}; "
                                 f"lock {self.path})") from None
            # The holder may have removed the file between our open and flock: retry.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        previous = os.read(fd, 4096).decode(errors="replace")
        if previous.strip():
            LOG.info("took over the stale lock %s (%s, no longer running)", self.path, _holder(previous))
        info = {"pid": os.getpid(), "host": socket.gethostname(),
                "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "argv": sys.argv}
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(info) + "\n").encode(), 0)
        self._fd = fd
        return self

    def __exit__(self, *exc_info) -> None:
        if self._fd is not None:
            try:
                self.path.unlink(missing_ok=True)
            finally:
                os.close(self._fd)
                self._fd = None
