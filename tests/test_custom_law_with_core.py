"""A "module:Class" law runs in Python beside the controller FMU's C core, which gives the
feedforward and the torque noise: the law's torque is its own, the noise the independent
splitmix64/Box-Muller reference's, and the law's reference may hold more than the
controller's 16 steps (it is used for the metrics only)."""
from __future__ import annotations

import csv

import numpy as np

from helpers.noise_reference import normal_draws
from helpers.processes import sleigh

LAW = '''from harness import TorqueCommand


class P:
    def __init__(self, kp=0.1):
        self.kp = kp

    def reset(self):
        pass

    def command(self, t, outputs, step):
        return TorqueCommand(-self.kp * outputs["theta"])
'''
STEPS = [[float(i), 0.1 * i] for i in range(18)]
SCENARIO = f"""[scenario]
name = "custom"
duration = 30.0
step = 0.05

[forcing]
omega = 1.0
amplitude = -1.1403

[heading]
law = "mylaw:P"
options = {{ kp = 0.1 }}
reference = {STEPS}

[disturbance]
torque_noise = 0.01
seed = 3
"""


def test_a_custom_law_runs_beside_the_cores_feedforward_and_noise(tmp_path):
    (tmp_path / "mylaw.py").write_text(LAW)
    (tmp_path / "custom.toml").write_text(SCENARIO)
    done = sleigh("run", "custom.toml", "--out", "out", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "out" / "custom.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    column = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    assert column["time"].size == 601
    np.testing.assert_array_equal(column["heading_torque"], -0.1 * column["theta"])
    np.testing.assert_array_equal(column["noise_torque"], 0.01 * np.array(normal_draws(3, 601)))
    feedforward = -1.1403 * np.sin(column["time"])
    np.testing.assert_allclose(column["feedforward_torque"], feedforward, rtol=0, atol=1e-15)
    np.testing.assert_allclose(column["torque"], feedforward + column["heading_torque"]
                               + column["noise_torque"], rtol=0, atol=1e-15)
