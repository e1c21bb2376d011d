"""Fig. 11 (the steady paths of ``sleigh paths``) in a fresh process, for the memory its
samples take.

``python -m helpers.paths_memory FMU FOLDER PERIODS...`` runs figure_11 at A = 5, Omega = 1
for each number of periods (into FOLDER/PERIODS) and prints JSON: per number of periods,
the peak of the memory Python and numpy allocate during it (tracemalloc), in bytes."""
from __future__ import annotations

import json
import sys
import tracemalloc
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from harness.paper.figures import figure_11  # noqa: E402


def main() -> None:
    fmu, folder = sys.argv[1], Path(sys.argv[2])
    peaks = {}
    for periods in map(int, sys.argv[3:]):
        tracemalloc.start()
        figure_11(folder / str(periods), [5.0], 1.0, periods=periods, fmu_path=fmu)
        peaks[periods] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    print(json.dumps(peaks))


if __name__ == "__main__":
    main()
