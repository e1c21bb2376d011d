"""``sleigh run --jobs N``: scenario files run side by side in worker processes write what
one process writes, byte for byte; a failure of one writes nothing; Ctrl-C and SIGTERM end
the run and its workers at once, leaving the folder as it was."""
from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest

from helpers.processes import (communicate_or_explain, environment, session_processes, sleigh,
                               start, wait_for_no_orphans, wait_until)
from helpers.scenario_texts import replaced, scenario


def _files(folder: Path, names_and_durations) -> list[str]:
    paths = []
    for name, duration in names_and_durations:
        path = folder / f"{name}.toml"
        path.write_text(scenario(name, duration))
        paths.append(str(path))
    return paths


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())} if folder.exists() else {}


def test_two_jobs_write_what_one_writes(tmp_path):
    files = _files(tmp_path, [("first", 30.0), ("second", 20.0), ("third", 25.0)])
    outputs = {}
    for jobs in ("1", "2"):
        out = tmp_path / f"out{jobs}"
        done = sleigh("run", *files, "--out", str(out), "--json", "--jobs", jobs, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        outputs[jobs] = (done.stdout, _snapshot(out))
    (lines1, files1), (lines2, files2) = outputs["1"], outputs["2"]
    assert lines1 == lines2  # the metrics lines, in the order of the files
    assert [line.split('"name":"')[1].split('"')[0] for line in lines1.splitlines()] == \
        ["first", "second", "third"]
    assert sorted(files1) == sorted(files2) == sorted(
        [f"{n}{s}" for n in ("first", "second", "third") for s in (".csv", ".png", ".json")]
        + ["index.html"])
    for name, data in files1.items():
        assert files2[name] == data, f"{name} differs between --jobs 1 and --jobs 2"


def test_a_failing_scenario_among_jobs_writes_nothing(tmp_path):
    files = _files(tmp_path, [("good", 20.0)])
    bad = tmp_path / "bad.toml"
    bad.write_text(replaced("vnet = 0.2", "vnet = 40.0", scenario("bad", 20.0)))
    out = tmp_path / "out"
    done = sleigh("run", *files, str(bad), "--out", str(out), "--jobs", "2", cwd=tmp_path)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.toml" in lines[0] and "vnet" in lines[0], done.stderr
    assert "Traceback" not in done.stderr
    assert _snapshot(out) == {}


@pytest.mark.parametrize("jobs", ["0", "-1", "two"])
def test_a_bad_number_of_jobs_is_refused_in_one_line(tmp_path, jobs):
    files = _files(tmp_path, [("good", 20.0)])
    done = sleigh("run", *files, "--out", str(tmp_path / "out"), "--jobs", jobs, cwd=tmp_path)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and jobs in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_ends_the_run_and_its_workers_and_writes_nothing(tmp_path, signum):
    # Long enough that both workers are still running when the signal comes.
    files = _files(tmp_path, [("long1", 4000.0), ("long2", 4000.0), ("long3", 4000.0)])
    out = tmp_path / "out"
    out.mkdir()
    (out / "earlier.txt").write_text("kept\n")
    proc = start("run", *files, "--out", str(out), "--jobs", "2", cwd=tmp_path,
                 env=environment(tmp_path))
    try:
        # the leader and its two workers
        assert wait_until(lambda: len(session_processes(proc.pid)) >= 3, timeout=60), \
            session_processes(proc.pid)
        time.sleep(0.5)  # the workers are inside their runs
        assert proc.poll() is None, "the run ended before the signal"
        sent = time.monotonic()
        proc.send_signal(signum)
        _, err = communicate_or_explain(proc, timeout=30)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == (130 if signum == signal.SIGINT else 143), err
    assert took < 10.0, f"the run took {took:.1f} s to end"
    assert "Traceback" not in err, err
    assert wait_for_no_orphans(proc.pid) == []
    assert _snapshot(out) == {"earlier.txt": b"kept\n"}
    assert list((tmp_path / "scratch").iterdir()) == []  # no unpacked FMU left


def test_the_pool_takes_the_dearest_scenarios_first():
    # Longest processing time first: a [plan] (OMPL's search, the Python follower) before a
    # [path] (the follower) before a run of the native master, a longer run before a shorter.
    from harness.scenarios.batch import expected_cost
    from harness.scenarios.spec import load_scenario

    folder = Path(__file__).resolve().parents[1] / "scenarios"
    cost = {name: expected_cost(load_scenario(folder / f"{name}.toml"))
            for name in ("around-obstacle", "figure-eight", "paper-turn")}
    assert cost["around-obstacle"] > cost["figure-eight"] > cost["paper-turn"] > 0.0
    native = load_scenario(folder / "paper-turn.toml")
    assert expected_cost(native, "python") > cost["paper-turn"]  # --engine python: dearer
