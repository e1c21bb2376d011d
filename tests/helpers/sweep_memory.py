"""A sweep merge in a fresh process, for its peak memory (``VmHWM``).

``python -m helpers.sweep_memory FMU N_AMPLITUDES N_OMEGAS FOLDER`` writes a sweep CSV
holding the even grid points and a killed sweep's journal holding the odd ones (in
reverse order, so the merge must seek), streamed to disk without holding the rows,
then resumes the sweep (every point is there: nothing is computed, all is merged) and
prints JSON: the peak resident set before and after the merge, in MiB."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from harness.fmu.plant import _fmi_version
from harness.sweeps import storage
from harness.sweeps.rows import CSV_HEADER, SweepRow
from harness.sweeps.run import run_sweep, sweep_provenance
from harness.sweeps.spec import SweepGrid


def peak_mib() -> float:
    with open("/proc/self/status") as status:
        return next(float(line.split()[1]) for line in status if line.startswith("VmHWM:")) / 1024


def synthetic_row(grid: SweepGrid, index: int) -> SweepRow:
    """A converged row with exact, distinct, made-up values (the merge copies, never computes)."""
    amplitude, omega = grid.point(index)
    return SweepRow(A=amplitude, forcing_frequency=omega, u0=index / 7.0, vnet=-index / 3.0,
                    C_u=index * 1e-3, C_w=1.0 / (index + 1), periods=10 + index % 5,
                    max_multiplier=0.5 + index * 1e-9, converged=index % 11 != 0)


def synthetic_row_or_nan(grid: SweepGrid, index: int) -> SweepRow:
    row = synthetic_row(grid, index)
    if row.converged:
        return row
    nan = float("nan")
    return SweepRow(row.A, row.forcing_frequency, nan, nan, nan, nan, row.periods, nan, False)


def main() -> None:
    fmu, n_a, n_w, folder = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4])
    grid = SweepGrid(tuple(0.01 + i * 1e-3 for i in range(n_a)), tuple(15.0 + j * 1e-2 for j in range(n_w)))
    data = Path(fmu).read_bytes()
    record = sweep_provenance(grid, storage.fmu_sha256(data), _fmi_version(Path(fmu))[0])
    csv = folder / "sweep.csv"
    digests = np.zeros((grid.size, storage.DIGEST_SIZE), dtype=np.uint8)
    with open(csv, "w") as stream:
        stream.write(CSV_HEADER)
        for index in range(0, grid.size, 2):
            line = synthetic_row_or_nan(grid, index).csv_line()
            digests[index] = np.frombuffer(storage.row_digest(line.encode()), dtype=np.uint8)
            stream.write(line)
    storage.write_atomically(storage.provenance_path(csv),
                             json.dumps(storage.with_row_digests(record, digests)) + "\n")
    del digests
    with open(storage.journal_path(csv), "w") as stream:
        stream.write(storage.JOURNAL_MARK + json.dumps(record, sort_keys=True) + "\n" + CSV_HEADER)
        for index in range(grid.size - 1 if grid.size % 2 == 0 else grid.size - 2, 0, -2):
            stream.write(storage.journal_line(synthetic_row_or_nan(grid, index)))
    before = peak_mib()
    result = run_sweep(grid, csv, resume=True, fmu_path=fmu, progress=False)
    print(json.dumps({"points": grid.size, "computed": result.computed, "resumed": result.resumed,
                      "failed": result.failed, "peak_before_mib": before, "peak_after_mib": peak_mib()}))


if __name__ == "__main__":
    main()
