"""The Rust ``fmi`` crate 0.8.0 as a reader of model descriptions: tests/helpers/
fmi_crate_check (a small binary over the crate), built by cargo once into
build/fmi-crate-check (cargo's own cache: later builds take a fraction of a second).
``./build.sh test`` starts that build in the background before the suite; :func:`checker`'s
own ``cargo build`` waits for cargo's lock on the folder, then finds it done (a no-op), and
builds it here when nothing did (a run without ./build.sh).
:func:`checker` is None without cargo, or when the crate does not build here (its fmi-sys
runs bindgen, which needs libclang: ./build.sh installs it when cargo is there)."""
from __future__ import annotations

import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

from .paths import ROOT

CRATE = ROOT / "tests" / "helpers" / "fmi_crate_check"
TARGET = ROOT / "build" / "fmi-crate-check"
BUILD_TIMEOUT = 1200  # s: the first build compiles the crate and its ~160 dependencies (~7 CPU-min)


def cargo() -> str | None:
    found = shutil.which("cargo")
    if found:
        return found
    home = Path.home() / ".cargo" / "bin" / "cargo"
    return str(home) if home.is_file() else None


@lru_cache(maxsize=None)
def checker() -> tuple[Path | None, str]:
    """(the built binary, "") or (None, why not)."""
    program = cargo()
    if program is None:
        return None, "no cargo"
    run = subprocess.run([program, "build", "--release", "--locked", "--quiet",
                          "--manifest-path", str(CRATE / "Cargo.toml"), "--target-dir", str(TARGET)],
                         capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    if run.returncode != 0:
        return None, f"the fmi crate did not build: {run.stderr.strip()[-800:]}"
    return TARGET / "release" / "fmi-crate-check", ""
