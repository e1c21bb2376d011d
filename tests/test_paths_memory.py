"""``sleigh paths`` streams its steady paths: the samples go to the CSV piece by piece, so
the memory does not grow with the periods asked for (about 400 MB an amplitude at the cap
before), and the CSV holds exactly the samples of the path sampled whole."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from harness import defaults
from harness.analysis.limit_cycle import steady_path
from harness.paper.figures import FIG11_SETTLE_PERIODS
from helpers.paths import FMU_PATH, ROOT


def test_steady_paths_memory_does_not_grow_with_the_periods(tmp_path):
    short, long = 20, 220
    done = subprocess.run([sys.executable, "-m", "helpers.paths_memory", str(FMU_PATH),
                           str(tmp_path), str(short), str(long)], cwd=ROOT / "tests",
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    peaks = {int(k): v for k, v in json.loads(done.stdout).items()}
    extra_samples = (long - short) * defaults.SAMPLES_PER_PERIOD
    # The state rows of the extra samples alone (7 doubles each) were held, and more (the
    # CSV block, the times); streamed, the growth is a small fraction of them.
    state_rows = extra_samples * 7 * 8
    assert peaks[long] - peaks[short] < 0.4 * state_rows, (peaks, state_rows)

    rows = np.loadtxt(tmp_path / str(short) / "figure_11.csv", delimiter=",", skiprows=1)
    whole = steady_path(5.0, 1.0, short, fmu_path=FMU_PATH, settle_periods=FIG11_SETTLE_PERIODS)
    assert rows.shape == (whole.t.size, 5)
    for column, values in zip(rows.T[1:], (whole.t, whole.x, whole.y, whole.theta)):
        assert np.array_equal(column, values)
