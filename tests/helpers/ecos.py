"""Ecos (the ``ecospy`` wheel: the Ecos co-simulation engine's C library and CLI, with its
own SSP reader) as a third-party master of the archives ``sleigh run --ssp`` writes.

:func:`available` says why not where the wheel or its runtime (Debian's ``libtbb12``,
which ``./build.sh test`` installs) is missing.  :func:`run` steps an archive through the
library's own API and reads full-precision values after every step (its CSV writer keeps
six decimals)."""
from __future__ import annotations

import importlib
from functools import lru_cache
from pathlib import Path

import numpy as np


@lru_cache(maxsize=None)
def available() -> tuple[bool, str]:
    try:
        importlib.import_module("ecospy")  # loads libecosc.so, which needs libtbb.so.12
    except (ImportError, OSError) as error:
        return False, f"Ecos is not usable here: {error}"
    return True, ""


def run(archive: Path, parameter_set: str, step: float, stop_time: float, reals: list[str],
        integers: list[str] = ()) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Ecos's run of ``archive`` with ``parameter_set`` from 0 to ``stop_time`` [s] in fixed
    steps of ``step`` [s]: the time points and each ``instance::variable`` after every step
    (the first row after initialisation)."""
    from ecospy import EcosSimulation

    names = [*reals, *integers]
    rows: list[list[float]] = []
    simulation = EcosSimulation(step_size=step, ssp_path=str(archive))
    try:
        simulation.init(parameter_set=parameter_set)

        def record() -> None:
            rows.append([simulation.get_time(), *(simulation.get_real(k) for k in reals),
                         *(simulation.get_integer(k) for k in integers)])

        record()
        for _ in range(round(stop_time / step)):
            simulation.step()
            record()
        simulation.terminate()
    finally:
        simulation.free()
    table = np.array(rows, dtype=float)
    return table[:, 0], {name: table[:, 1 + i] for i, name in enumerate(names)}
