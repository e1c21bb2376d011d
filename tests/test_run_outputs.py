"""What ``sleigh run`` and ``sleigh regression --update`` write: through temporaries renamed
into place (an interrupted run leaves the earlier complete set), never over an earlier run
without ``--overwrite``, and an index.html that lists every run in the folder."""
from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from harness.cli.main import main
from harness.regression import SignalTable, read_table, write_table
from helpers.processes import environment, start
from helpers.scenario_texts import replaced, scenario


def _scenario(folder: Path, name: str, duration: float = 20.0, extra: str = "") -> Path:
    path = folder / f"{name}.toml"
    path.write_text(scenario(name, duration) + extra)
    return path


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupted_run_leaves_the_earlier_outputs(tmp_path, signum):
    # 400 s at 0.05 s: an 8 000-line CSV, written and plotted in about half a second.
    toml = _scenario(tmp_path, "long", duration=400.0)
    out = tmp_path / "out"
    env = environment(tmp_path)
    first = start("run", str(toml), "--out", str(out), "--json", cwd=tmp_path, env=env)
    _, err = first.communicate(timeout=180)
    assert first.returncode == 0, err
    before = _snapshot(out)
    assert sorted(before) == ["index.html", "long.csv", "long.json", "long.png"]
    assert before["long.csv"].count(b"\n") > 8_000
    csv_stat = os.stat(out / "long.csv")

    second = start("run", str(toml), "--out", str(out), "--json", "--overwrite", cwd=tmp_path,
                   env=env)
    try:
        # The moment the new CSV is being written: its temporary appears (or, with an
        # in-place writer, long.csv itself changes).
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and second.poll() is None:
            now = os.stat(out / "long.csv")
            if _temporaries(out) or (now.st_ino, now.st_size, now.st_mtime_ns) != (
                    csv_stat.st_ino, csv_stat.st_size, csv_stat.st_mtime_ns):
                break
            time.sleep(0.002)
        assert second.poll() is None, "the run ended before it wrote anything"
        second.send_signal(signum)
        _, err = second.communicate(timeout=60)
    finally:
        if second.poll() is None:
            second.kill()
    assert second.returncode == (130 if signum == signal.SIGINT else 143), err
    after = _snapshot(out)
    assert sorted(after) == sorted(before), "a temporary or a new file was left"
    for name, data in before.items():
        assert after[name] == data, f"{name} changed"


def test_an_earlier_run_is_refused_without_overwrite(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(_scenario(tmp_path, "turn")), "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.iterdir()}
    # Same name, and a vnet the feedforward cannot reach: the refusal comes first, before
    # the feedforward is solved or anything runs.
    again = tmp_path / "again"
    again.mkdir()
    (again / "turn.toml").write_text(replaced("vnet = 0.2", "vnet = 50.0", scenario("turn")))
    status = main(["run", str(again / "turn.toml"), "--out", str(out)])
    captured = capsys.readouterr()
    assert status == 2
    assert captured.err.splitlines() == [
        f"sleigh run: error: {out / 'turn.csv'} exists (an earlier run of scenario 'turn'); "
        "pass --overwrite to replace it"]
    assert captured.out == ""
    assert {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.iterdir()} == before


def test_index_lists_every_run_in_the_folder(tmp_path, capsys):
    out = tmp_path / "out"
    first, second = _scenario(tmp_path, "first"), _scenario(tmp_path, "second")
    assert main(["run", str(first), "--out", str(out), "--json"]) == 0
    assert main(["run", str(second), "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    page = (out / "index.html").read_text()
    assert page.count("<tr><td>first</td>") == 1 and page.count("<tr><td>second</td>") == 1
    assert 'href="first.csv"' in page and 'href="second.csv"' in page
    # A run removed from the folder leaves the index at the next run; a JSON file that is
    # not a run's metrics is not listed.
    for suffix in (".csv", ".png", ".json"):
        (out / f"second{suffix}").unlink()
    (out / "notes.json").write_text('{"name": "someone else"}')
    assert main(["run", str(first), "--out", str(out), "--json", "--overwrite"]) == 0
    page = (out / "index.html").read_text()
    assert "<tr><td>first</td>" in page and "second" not in page and "someone" not in page
    assert _temporaries(out) == []


def test_regression_reference_write_failing_midway_keeps_the_old_file(tmp_path):
    path = tmp_path / "reference.csv"
    good = SignalTable(time=np.arange(5.0), signals={"theta": np.linspace(0.0, 1.0, 5)})
    write_table(path, good)
    before = path.read_bytes()
    # A signal that cannot be formatted after 3000 good rows: the writer fails mid-file.
    bad_values = np.array([0.5] * 3000 + ["not a number"], dtype=object)
    bad = SignalTable(time=np.arange(3001.0), signals={"theta": bad_values})
    with pytest.raises(ValueError):
        write_table(path, bad)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["reference.csv"]
    assert read_table(path).time.size == 5
