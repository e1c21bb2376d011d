"""Scenario files exported as SSP archives by real ``sleigh run FILE --ssp OUT.ssp``
processes, for the tests that run the archives in other masters."""
from __future__ import annotations

from pathlib import Path
from typing import Iterable

from helpers.processes import environment, sleigh


def export_scenarios(scenario_files: Iterable[Path], out: Path) -> dict[str, Path]:
    """Each scenario file's archive ``out/STEM.ssp`` (a ``sleigh run --ssp`` process each,
    which must succeed and say what it wrote), by the file's stem."""
    written = {}
    for path in scenario_files:
        target = out / f"{path.stem}.ssp"
        done = sleigh("run", str(path), "--ssp", str(target), cwd=out, env=environment(out))
        assert done.returncode == 0, done.stderr
        assert f"wrote {target}" in done.stdout, done.stdout
        written[path.stem] = target
    return written
