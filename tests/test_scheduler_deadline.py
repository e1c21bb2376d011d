"""``--scheduler-timeout`` is a deadline (a real ``sleigh sweep`` against a real TCP server
that accepts connections and never answers): the sweep exits 2 with one line, no Dask
traceback, soon after the timeout (it used to wait for ever)."""
from __future__ import annotations

import socket
import threading
import time

from helpers.processes import sleigh

#: Seconds the sweep is allowed beyond its --scheduler-timeout of 2 s, from its first
#: connection to its exit (the sweep used to be still waiting after 60 s).
LIMIT = 8.0


class SilentPeer:
    """A TCP server on 127.0.0.1 that accepts every connection and never writes a byte."""

    def __init__(self) -> None:
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port = self.server.getsockname()[1]
        self.accepted: list[socket.socket] = []
        self.first_accepted: float | None = None
        self._thread = threading.Thread(target=self._accept, daemon=True)
        self._thread.start()

    def _accept(self) -> None:
        while True:
            try:
                connection, _ = self.server.accept()
            except OSError:  # closed
                return
            if self.first_accepted is None:
                self.first_accepted = time.monotonic()
            self.accepted.append(connection)

    def close(self) -> None:
        self.server.close()
        for connection in self.accepted:
            connection.close()


def test_a_scheduler_that_never_answers_is_one_line_exit_2_within_the_deadline(tmp_path):
    peer = SilentPeer()
    try:
        done = sleigh("sweep", "--amplitude", "1:2:2", "--omega", "1", "--out", "out",
                      "--scheduler", f"tcp://127.0.0.1:{peer.port}", "--scheduler-timeout", "2",
                      cwd=tmp_path, timeout=60)
        ended = time.monotonic()
        accepted = len(peer.accepted)
    finally:
        peer.close()
    assert accepted >= 1  # it did reach the peer: the wait is the handshake's
    elapsed = ended - peer.first_accepted
    print(f"ended {elapsed:.1f} s after its first connection ({accepted} accepted)")
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().splitlines() == [
        f"sleigh sweep: error: cannot reach the scheduler 'tcp://127.0.0.1:{peer.port}': "
        "no answer within 2 s (--scheduler-timeout)"], done.stderr
    assert elapsed < 2 + LIMIT, elapsed
    assert not (tmp_path / "out" / "sweep.csv").exists()
    assert not (tmp_path / "out" / "sweep.csv.partial").exists()


def test_a_refused_connection_is_one_line_exit_2_naming_the_cause(tmp_path):
    closed = socket.create_server(("127.0.0.1", 0))
    port = closed.getsockname()[1]
    closed.close()  # nothing listens there now
    done = sleigh("sweep", "--amplitude", "1:2:2", "--omega", "1", "--out", "out",
                  "--scheduler", f"tcp://127.0.0.1:{port}", "--scheduler-timeout", "1",
                  cwd=tmp_path, timeout=60)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        f"sleigh sweep: error: cannot reach the scheduler 'tcp://127.0.0.1:{port}': Timed out "
        "trying to connect"), done.stderr
