"""`sleigh run` of a waypoint scenario (the Python engine, whose built-in laws run the
controller FMU's C core) against the independent reference of
tests/helpers/waypoint_reference.py fed the run's own plant outputs: the heading torque, the
reference heading and the waypoint times are the definition's; and the controller's caps
(16 reference steps, 64 waypoints) refused naming the key."""
from __future__ import annotations

import csv
import json
import math

import pytest

from helpers.processes import sleigh
from helpers.waypoint_reference import WaypointReference

WAYPOINTS = [[3.0, 0.0], [6.0, 1.5], [6.0, 4.0]]
SCENARIO = f"""[scenario]
name = "zigzag"
duration = 80.0
step = 0.05

[forcing]
omega = 1.0
amplitude = -1.1403

[heading]
law = "pd"
kp = 0.12
kd = 0.6
torque_limit = 0.1
waypoints = {WAYPOINTS}
acceptance_radius = 1.0
"""


def test_sleigh_run_follows_waypoints_as_defined(tmp_path):
    (tmp_path / "zigzag.toml").write_text(SCENARIO)
    done = sleigh("run", "zigzag.toml", "--out", "out", "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout.splitlines()[-1])
    with open(tmp_path / "out" / "zigzag.csv", newline="") as f:
        rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    assert len(rows) == 1601
    reference = WaypointReference(WAYPOINTS, 1.0, 0.12, 0.6, 2.0 * math.pi, 1.0, 0.1)
    times = []
    for row in rows:
        point = reference.point(row["time"], row["theta"], row["omega"], row["x"], row["y"],
                                row["u"])
        times += [row["time"]] * (point.reached - len(times))
        assert row["heading_torque"] == pytest.approx(point.heading_torque, rel=1e-9,
                                                      abs=1e-12), row["time"]
        assert row["theta_reference"] == pytest.approx(point.theta_reference, rel=1e-9,
                                                       abs=1e-12), row["time"]
    assert len(times) == 3 and metrics["waypoint_times"] == times
    assert metrics["waypoints_reached"] == 3


@pytest.mark.parametrize("key, entries, cap", [
    ("waypoints", [[float(i), 0.0] for i in range(65)], "at most 64 waypoints"),
    ("reference", [[float(i), 0.0] for i in range(17)], "at most 16 steps"),
])
def test_the_controllers_caps_are_refused_naming_the_key(tmp_path, key, entries, cap):
    text = SCENARIO.replace(f"waypoints = {WAYPOINTS}", f"{key} = {entries}")
    (tmp_path / "big.toml").write_text(text)
    done = sleigh("run", "big.toml", "--out", "out", cwd=tmp_path)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert f"heading.{key}" in done.stderr and cap in done.stderr and "has" in done.stderr
