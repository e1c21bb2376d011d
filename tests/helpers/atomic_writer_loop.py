"""A process that commits a set of four files with :func:`harness.fileio.atomic_paths` in
a loop until a signal stops it; prints ``ready`` once the first set is in place.  It has a
second thread, as ``sleigh`` has (numpy's BLAS threads): a signal the main thread blocks is
then delivered to another thread, and Python still raises it in the main thread."""
from __future__ import annotations

import signal
import sys
import threading
import time
from pathlib import Path

from harness.fileio import atomic_paths


def main(folder: str) -> None:
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # as the CLI turns it into an exception
    threading.Thread(target=time.sleep, args=(3600,), daemon=True).start()
    names = [Path(folder) / f"file{k}.txt" for k in range(4)]
    count = 0
    while True:
        with atomic_paths(names) as temporaries:
            for temporary in temporaries:
                temporary.write_text(f"{count}\n")
        count += 1
        if count == 1:
            print("ready", flush=True)


if __name__ == "__main__":
    try:
        main(sys.argv[1])
    except KeyboardInterrupt:
        sys.exit(130)
