"""``sleigh run`` warns of the harmonic-balance truncation as ``sleigh feedforward`` does
(one check, :func:`harness.analysis.exact_feedforward.truncation_warning`): with vnet = 5 m/s
the K = 1 amplitude reaches about 4.48 m/s, one line on stderr and the same text in the
metrics' ``warnings``; the open-loop run confirms the speed the warning announces."""
from __future__ import annotations

import json
import re

from helpers.processes import sleigh


def _scenario(tmp_path, name: str, vnet: float, duration: float):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[scenario]\nduration = {duration}\n\n[forcing]\nvnet = {vnet}\n'
                    'harmonics = 1\n\n[heading]\nlaw = "none"\n')
    return path


def test_sleigh_run_warns_of_the_truncation_like_sleigh_feedforward(tmp_path):
    fast = _scenario(tmp_path, "fast", 5.0, 60.0)
    slow = _scenario(tmp_path, "slow", 0.2, 7.0)
    done = sleigh("run", str(fast), str(slow), "--out", str(tmp_path / "out"), "--json",
                  cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    warnings = [line for line in done.stderr.splitlines() if "warning" in line]
    assert len(warnings) == 1, done.stderr
    prefix = f"sleigh run: warning: {fast}: harmonic-balance truncation estimate "
    assert warnings[0].startswith(prefix), warnings[0]
    assert warnings[0].endswith('; set [forcing] harmonics = "exact"')
    metrics = {m["name"]: m for m in map(json.loads, done.stdout.splitlines())}
    assert metrics["fast"]["warnings"] == [warnings[0].removeprefix("sleigh run: warning: ")]
    assert metrics["slow"]["warnings"] == []
    # the same check and text as sleigh feedforward's (its hint aside)
    feedforward = sleigh("feedforward", "--vnet", "5", "--omega", "1", "--harmonics", "1",
                         "--json", cwd=tmp_path, timeout=120)
    assert feedforward.returncode == 0, feedforward.stderr
    theirs = feedforward.stderr.strip().removeprefix("sleigh feedforward: warning: ")
    ours = warnings[0].removeprefix(prefix[:-len("harmonic-balance truncation estimate ")])
    assert ours.split("; set")[0] == theirs.split("; use --exact")[0]
    announced = float(re.search(r"is (\S+) m/s", ours).group(1))
    # open loop from rest for 60 s: the last period's v_net is near the announced limit cycle's
    assert abs(metrics["fast"]["vnet_final"] - announced) < 0.01 * announced
    assert metrics["fast"]["vnet_final"] < 0.95 * 5.0
