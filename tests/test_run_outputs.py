"""What ``sleigh run`` and ``sleigh regression --update`` write: through temporaries renamed
into place (an interrupted run leaves the earlier complete set), never over an earlier run
without ``--overwrite``, and an index.html that lists every run in the folder."""
from __future__ import annotations

import json
import math
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from harness.cli.main import main
from harness.regression import SignalTable, read_table, write_table
from helpers.paths import ROOT
from helpers.processes import environment, sleigh, start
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


# -- the index page and the plots ----------------------------------------------------------------

# One waypoint 10 m ahead, reached after about 60 s; then T_I = 0 and the sleigh runs on
# under the feedforward for the remaining 140 s, about 28 m at 0.2 m/s.
ONE_WAYPOINT = replaced('law = "integral"\nreference = [[0.0, 0.0], [10.0, 1.0]]\n',
                        'law = "pd"\nkp = 0.12\nkd = 0.6\ntorque_limit = 0.1\n'
                        'waypoints = [[10.0, 0.0]]\nacceptance_radius = 1.0\n',
                        replaced('name = "ok"', 'name = "past-waypoint"',
                                 replaced("duration = 20.0", "duration = 200.0")))


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """``sleigh run`` of a short integral turn and of the one-waypoint run, into one folder."""
    tmp_path = tmp_path_factory.mktemp("runs")
    (tmp_path / "past-waypoint.toml").write_text(ONE_WAYPOINT)
    short = _scenario(tmp_path, "short turn")
    done = sleigh("run", str(short), str(tmp_path / "past-waypoint.toml"), "--out",
                  str(tmp_path / "out"), "--json", cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr
    return tmp_path / "out"


def test_every_metric_has_a_label_and_a_unit(run_folder):
    from harness.scenarios.output import METRICS

    page = (run_folder / "index.html").read_text()
    for name in ("short turn", "past-waypoint"):
        metrics = json.loads((run_folder / f"{name}.json").read_text())
        for key in set(metrics) - {"name"}:
            assert METRICS[key].label and METRICS[key].unit, key
            assert f"<code>{key}</code>" in page, key


def test_the_path_panel_keeps_the_waypoints_in_view(run_folder):
    """After the last waypoint the run goes on for 140 s with T_I = 0, about 28 m: the path
    panel's view holds the waypoint and the path up to it (with its margin), not the
    whole run, which would squash the waypoint's region into a corner of the panel."""
    from harness.scenarios.output import PATH_VIEW_MARGIN, PATH_VIEW_MIN_MARGIN, path_view

    metrics = json.loads((run_folder / "past-waypoint.json").read_text())
    reached = metrics["waypoint_times"]
    assert metrics["waypoints_reached"] == 1 and 30.0 < reached[0] < 120.0
    data = np.genfromtxt(run_folder / "past-waypoint.csv", delimiter=",", names=True)
    t, x, y = data["time"], data["x"], data["y"]
    assert math.hypot(x[-1] - 10.0, y[-1]) > 20.0          # it ran far past the waypoint
    (x0, x1), (y0, y1) = path_view(t, x, y, [(10.0, 0.0)], reached)
    until = t <= reached[0]
    xs, ys = np.append(x[until], 10.0), np.append(y[until], 0.0)
    margin = max(PATH_VIEW_MARGIN * max(np.ptp(xs), np.ptp(ys)), PATH_VIEW_MIN_MARGIN)
    assert (x0, x1, y0, y1) == pytest.approx((xs.min() - margin, xs.max() + margin,
                                              ys.min() - margin, ys.max() + margin))
    assert not (x0 <= x[-1] <= x1 and y0 <= y[-1] <= y1)   # the end is out of view
    # Not every waypoint reached, or a path that stays in view: the whole path is shown.
    assert path_view(t, x, y, [(10.0, 0.0), (500.0, 0.0)], reached) is None
    assert path_view(t[until], x[until], y[until], [(10.0, 0.0)], reached) is None


def test_run_index_in_a_browser(run_folder):
    """index.html of ``sleigh run --out`` in headless Chromium: every plot loads, every link
    answers 200 (a name with a blank in it too), no console error, every file linked, every
    column under its label and unit."""
    from harness.scenarios.output import METRICS
    from helpers.browser import check_folder_page, require_browser

    require_browser()
    page, on_disk = check_folder_page(run_folder)
    assert len(page.images) == 2 and len(on_disk) == 6
    for key in ("amplitude", "settling_time", "waypoints_reached"):
        assert f"{METRICS[key].label} ({METRICS[key].unit})" in page.text, key


def test_the_browser_check_sees_a_broken_page(run_folder, tmp_path):
    """The same check over a copy of the folder with a plot removed, a CSV removed and a
    script error: each is reported (the browser test above can fail); afterwards the test
    process can run an asyncio loop again."""
    import shutil

    from helpers.browser import assert_page_is_whole, load_page, require_browser, served

    require_browser()
    broken = tmp_path / "broken"
    shutil.copytree(run_folder, broken)
    (broken / "past-waypoint.png").unlink()
    (broken / "past-waypoint.csv").unlink()
    page_path = broken / "index.html"
    page_path.write_text(page_path.read_text().replace("</body>",
                                                       "<script>undefinedName()</script></body>"))
    with served(broken) as base:
        page = load_page(base + "index.html")
    assert [src.rsplit("/", 1)[1] for src, width in page.images if width == 0] == [
        "past-waypoint.png"]
    assert {link.rsplit("/", 1)[1] for link, status in page.link_status.items()
            if status == 404} == {"past-waypoint.png", "past-waypoint.csv"}
    assert any("undefinedName" in error for error in page.console_errors), page.console_errors
    with pytest.raises(AssertionError, match="images that did not load"):
        assert_page_is_whole(page)
    # and the browser's driver is gone with its asyncio loop (Dask's client runs its own)
    import asyncio

    asyncio.run(asyncio.sleep(0))


def test_a_planned_animated_run_in_a_browser(tmp_path):
    """A [plan] run with --animate (the around-obstacle scenario, cut to 60 s and to fewer
    RRT* iterations): every metric of its JSON (the path and plan metrics too) is under its
    label and unit on the index, and the page, its PNG and its GIF load in Chromium."""
    from harness.scenarios.output import METRICS
    from helpers.browser import check_folder_page, require_browser

    text = (ROOT / "scenarios" / "around-obstacle.toml").read_text()
    text = text.split("[regression]")[0].replace("duration = 360.0", "duration = 60.0")
    text = text.replace("iterations = 500", "iterations = 150")
    (tmp_path / "planned.toml").write_text(text)
    done = sleigh("run", str(tmp_path / "planned.toml"), "--out", str(tmp_path / "out"),
                  "--json", "--animate", cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr
    out = tmp_path / "out"
    metrics = json.loads((out / "around-obstacle.json").read_text())
    assert {"cross_track_rms", "min_clearance", "path_length", "arrival_time"} <= set(metrics)
    page_text = (out / "index.html").read_text()
    for key in set(metrics) - {"name"}:
        assert METRICS[key].label and METRICS[key].unit, key
        assert f"<code>{key}</code>" in page_text, key
    require_browser()
    page, on_disk = check_folder_page(out)
    assert len(page.images) == 2  # the PNG and the GIF
    assert on_disk == {"around-obstacle.csv", "around-obstacle.png", "around-obstacle.json",
                       "around-obstacle.gif"}



class _FullDisk:
    """A binary stream that refuses every write, as a full disk does."""

    def write(self, data) -> int:
        raise OSError(28, "No space left on device")


def _png_in_new_thread(run) -> bytes:
    """The plot of ``run`` drawn by a thread of its own: the first of a new figure."""
    import io
    import threading

    from harness.scenarios.output import write_plot

    found: list[bytes] = []
    stream = io.BytesIO()
    thread = threading.Thread(target=lambda: found.append(write_plot(stream, run).getvalue()))
    thread.start()
    thread.join()
    assert len(found) == 1
    return found[0]


def test_the_plot_figure_is_drawn_again_without_leftovers(tmp_path):
    """The plots of a thread share one figure and its panels (write_plot): the shipped
    scenarios' plots (a plan's discs, views limited to the waypoints, reference paths, a
    v_net target...), drawn one after another, the first twice, and after a failed write,
    each have the bytes of their plot on a new figure."""
    import io

    from harness.scenarios.output import write_plot
    from harness.scenarios.run import prepare, run_scenario
    from harness.scenarios.spec import load_scenario

    runs = []
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        spec = load_scenario(path)
        runs.append(run_scenario(spec, prepare(spec)))
    fresh = [_png_in_new_thread(run) for run in runs]
    assert all(png.startswith(b"\x89PNG") for png in fresh)
    assert len(set(fresh)) == len(fresh)
    for k in [*range(len(runs) - 1, -1, -1), 0]:
        assert write_plot(io.BytesIO(), runs[k]).getvalue() == fresh[k], runs[k].scenario.name
    with pytest.raises(OSError):
        write_plot(_FullDisk(), runs[-1])
    assert write_plot(io.BytesIO(), runs[1]).getvalue() == fresh[1]


def _plot_bytes(run) -> tuple[bytes, int]:
    """The plot of ``run``, and the id of the canvas it was drawn on."""
    import io

    from harness.scenarios.output import _scenario_panels, write_plot

    data = write_plot(io.BytesIO(), run).getvalue()
    return data, id(_scenario_panels()[0].canvas)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="pools fork on Linux only")
def test_workers_forked_after_a_plot_draw_their_own_glyphs(tmp_path):
    """Workers forked from a process that has drawn a plot (its fonts open) plot side by
    side the bytes it plots, each on a canvas (a renderer, a mathtext parser) of its own:
    never through the parent's FreeType faces, whose font files the processes would read
    at one shared file offset ("FT_Load_Glyph failed: invalid outline", or wrong glyphs,
    now and then: the canvas is checked too)."""
    from harness.errors import HarnessError
    from harness.scenarios.run import prepare, run_scenario
    from harness.scenarios.spec import load_scenario
    from harness.workers import run_pool

    runs = []
    for name in ("paper-turn", "pd-turn", "square"):
        spec = load_scenario(ROOT / "scenarios" / f"{name}.toml")
        runs.append(run_scenario(spec, prepare(spec)))
    expected = [_plot_bytes(run) for run in runs]
    canvas = expected[0][1]
    plots = 12
    found = dict(run_pool(_plot_bytes, [(runs[k % 3],) for k in range(plots)], 2,
                          broken=lambda: HarnessError("a worker died")))
    assert [found[k][0] == expected[k % 3][0] for k in range(plots)] == [True] * plots
    assert canvas not in {found[k][1] for k in range(plots)}
