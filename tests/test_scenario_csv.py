"""A run's CSV text (harness.scenarios.output.write_csv) is numpy's ``savetxt`` text byte for
byte: the header, ``%.17g`` values, NaN and infinities, across the block boundary."""
import io
from types import SimpleNamespace

import numpy as np
import pytest

from harness.scenarios.output import CSV_BLOCK_ROWS, write_csv


@pytest.mark.parametrize("rows", [1, CSV_BLOCK_ROWS - 1, CSV_BLOCK_ROWS, 2 * CSV_BLOCK_ROWS + 7])
def test_the_csv_is_savetxts_text(tmp_path, rows):
    rng = np.random.default_rng(rows)
    time = np.arange(rows) * 0.05
    signals = {"u": rng.normal(size=rows) * 10.0 ** rng.integers(-300, 300, rows),
               "theta": rng.normal(size=rows), "torque": np.zeros(rows)}
    signals["theta"][::5] = np.nan
    signals["torque"][1::7] = np.inf
    signals["torque"][2::7] = -np.inf
    signals["torque"][3::7] = -0.0
    result = SimpleNamespace(signals=signals, run=SimpleNamespace(time=time))
    expected = io.BytesIO()
    np.savetxt(expected, np.column_stack([time] + list(signals.values())), delimiter=",",
               fmt="%.17g", header="time,u,theta,torque", comments="")
    stream = io.BytesIO()
    write_csv(stream, result)
    assert stream.getvalue() == expected.getvalue()
    write_csv(tmp_path / "run.csv", result)
    assert (tmp_path / "run.csv").read_bytes() == expected.getvalue()
