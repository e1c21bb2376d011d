"""The period means theta_mean, x_mean, y_mean that `sleigh run` writes to its CSV are the
controller's (the C core's outputs, recorded by either engine) and are the definition of
docs/scenarios.md: the independent reference of tests/helpers/waypoint_reference.py fed the
run's own plant outputs, for laws without waypoints; a wheel offset b != 1 in [model] and
[plant] so that the slopes (4)-(5) of x, y matter."""
from __future__ import annotations

import csv
import math

import pytest

from helpers.processes import sleigh
from helpers.waypoint_reference import WaypointReference

B = 0.6
SCENARIO = """[scenario]
name = "means"
duration = 20.0
step = 0.05

[plant]
b = {b}

[model]
b = {b}

[forcing]
omega = 1.0
amplitude = -1.1403

[heading]
{heading}
"""
HEADINGS = {
    "integral": 'law = "integral"\nki = 0.003\nreference = [[0.0, 0.0], [8.0, 0.5]]',
    "pd": 'law = "pd"\nkp = 0.12\nkd = 0.6\nreference = [[0.0, 0.3]]',
    "none": 'law = "none"',
}


@pytest.mark.parametrize("law, engine", [("integral", "native"), ("pd", "python"),
                                         ("none", "native")])
def test_the_csv_period_means_are_the_definition(tmp_path, law, engine):
    (tmp_path / "means.toml").write_text(SCENARIO.format(b=B, heading=HEADINGS[law]))
    done = sleigh("run", "means.toml", "--out", "out", "--engine", engine, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "out" / "means.csv", newline="") as f:
        rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    assert len(rows) >= 401 and rows[-1]["time"] == 20.0
    reference = WaypointReference([], 1.0, 0.0, 0.0, 2.0 * math.pi, B)
    for row in rows:
        point = reference.point(row["time"], row["theta"], row["omega"], row["x"], row["y"],
                                row["u"])
        for name in ("theta_mean", "x_mean", "y_mean"):
            assert row[name] == pytest.approx(getattr(point, name), rel=1e-12, abs=1e-12), \
                (name, row["time"])
    assert abs(rows[-1]["x_mean"]) > 0.1 or abs(rows[-1]["y_mean"]) > 0.1
