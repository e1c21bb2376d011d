"""Add (or replace) binaries of other platforms in a packed FMU, keeping it
deterministic: entries sorted, every entry dated as the archive's
modelDescription.xml.  Used by ./build.sh for the cross-compiled binaries.

    python fmu/tools/add_binaries.py FMU PLATFORM=FILE [PLATFORM=FILE ...]
"""
from __future__ import annotations

import sys
import zipfile
from pathlib import Path

from harness.fmu.packaging import deterministic_zip


def main(argv: list[str]) -> int:
    fmu = Path(argv[0])
    with zipfile.ZipFile(fmu) as archive:
        entries = {i.filename: archive.read(i.filename) for i in archive.infolist()}
        date = archive.getinfo("modelDescription.xml").date_time
    for pair in argv[1:]:
        platform, _, file = pair.partition("=")
        path = Path(file)
        entries[f"binaries/{platform}/{path.name}"] = path.read_bytes()
    fmu.write_bytes(deterministic_zip(entries, date))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
