"""Sweeps (harness.sweeps, Issue 4): grid points against scipy, closed paths against the
paper, a real Dask LocalCluster, an interrupted-and-resumed sweep, the CLI's errors."""
from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from harness.analysis.limit_cycle import find_limit_cycle
from harness.cli import main
from harness.errors import SweepError
from harness.fmu import open_plant
from harness.paper import figures
from harness.sweeps import (CSV_HEADER, SweepGrid, closed_path_amplitudes, parse_spec, read_rows,
                            run_sweep)
from harness.sweeps import backends, storage
from harness.sweeps import run as sweep_run
from helpers.shooting import scipy_limit_cycle

from helpers.paths import ROOT  # noqa: E402


@pytest.fixture(scope="module")
def plant(fmu_path):
    with open_plant(fmu_path) as p:
        yield p


def _data_lines(path: Path) -> list[str]:
    return path.read_text().splitlines(keepends=True)[1:]


# -- SPECs -----------------------------------------------------------------------------------

def test_parse_spec():
    assert parse_spec("0:40:5") == (0.0, 10.0, 20.0, 30.0, 40.0)
    assert parse_spec("5,10,16.82,20") == (5.0, 10.0, 16.82, 20.0)
    assert parse_spec("3") == (3.0,)
    for bad in ("", "1:2", "1:2:x", "2:1:3", "a,b", "1,1", "1:2:0", "nan", "1:1:3"):
        with pytest.raises(SweepError):
            parse_spec(bad)
    with pytest.raises(SweepError, match="omega"):
        SweepGrid((1.0,), (0.0, 1.0))


@pytest.mark.parametrize("argv, word", [
    (["--amplitude", "1:2", "--omega", "1"], "1:2"),
    (["--amplitude", "1,x", "--omega", "1"], "x"),
    (["--amplitude", "1", "--omega", "0:2:3"], "omega"),
    (["--amplitude", "1", "--omega", "-1"], "-1"),
])
def test_cli_bad_input_is_one_line(tmp_path, capsys, argv, word):
    assert main(["sweep", *argv, "--out", str(tmp_path), "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]


def test_cli_unreachable_scheduler_is_one_line(tmp_path, capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code = main(["sweep", "--amplitude", "1,2", "--omega", "1", "--out", str(tmp_path),
                 "--scheduler", f"tcp://127.0.0.1:{port}", "--scheduler-timeout", "1", "--json"])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(port) in err[0]
    assert not (tmp_path / "sweep.csv").exists()


# -- values ------------------------------------------------------------------------------------

def test_grid_points_match_independent_scipy(tmp_path):
    grid = SweepGrid((0.0, 3.0, 12.0), (2.0, 7.5))
    result = run_sweep(grid, tmp_path / "sweep.csv", workers=2, progress=False)
    assert [r.key for r in result.rows] == list(grid.points)
    for row in result.rows:
        assert row.converged
        if row.A == 0.0:
            assert (row.u0, row.vnet, row.max_multiplier) == (0.0, 0.0, 1.0)
            continue
        ref = scipy_limit_cycle(row.A, row.forcing_frequency)
        assert row.u0 == pytest.approx(ref["u0"], rel=1e-6)
        assert row.vnet == pytest.approx(ref["vnet_signed"], rel=1e-6)
        assert 0.0 < row.max_multiplier < 1.0
    text = (tmp_path / "sweep.csv").read_text()
    assert text.startswith("A,omega,u0,vnet,C_u,C_w,periods,max_multiplier,converged\n")
    assert text.count("\n") == 1 + grid.size
    # The first row solved without a converged neighbour before it (the rest point is none;
    # the serpentine order solves A = 3 from Omega = 7.5) is exactly find_limit_cycle's value
    # from rest (repr round trip); a later one is warm-started: the same cycle to the
    # shooting tolerance, in fewer periods.
    row = result.rows[3]
    cycle = find_limit_cycle(row.A, row.forcing_frequency, with_hb_error=False)
    assert (row.u0, row.vnet, row.C_u, row.C_w, row.periods) == (
        cycle.u0, cycle.vnet_signed, cycle.C_u, cycle.C_w, cycle.periods)
    row = result.rows[-1]
    cycle = find_limit_cycle(row.A, row.forcing_frequency, with_hb_error=False)
    for got, cold in ((row.u0, cycle.u0), (row.vnet, cycle.vnet_signed), (row.C_u, cycle.C_u),
                      (row.C_w, cycle.C_w)):
        assert got == pytest.approx(cold, rel=1e-8)
    assert row.periods < cycle.periods


def test_closed_paths_match_the_paper(plant):
    """Section 7: closed paths at A ~ 16.82 and A ~ 175.4 (Omega = 1)."""
    roots = closed_path_amplitudes(1.0, 200.0, plant=plant)
    assert len(roots) == 2
    assert round(roots[0], 2) == 16.82 and round(roots[1], 1) == 175.4
    for a in roots:
        at = find_limit_cycle(a, 1.0, plant=plant, with_hb_error=False)
        assert at.converged and at.vnet <= 1e-6
        below = find_limit_cycle(a - 1e-6, 1.0, plant=plant, with_hb_error=False).vnet_signed
        above = find_limit_cycle(a + 1e-6, 1.0, plant=plant, with_hb_error=False).vnet_signed
        assert below * above < 0.0  # refined to 1e-6 in A


def test_cli_closed_paths(capsys):
    assert main(["closed-paths", "--omega", "1", "--max-amplitude", "20", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert list(result) == ["amplitudes"]
    assert len(result["amplitudes"]) == 1 and round(result["amplitudes"][0], 2) == 16.82
    with pytest.raises(SystemExit) as exc:
        main(["closed-paths", "--omega", "-1", "--json"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'-1'" in err[0], err


def test_failed_point_is_marked_and_counted(tmp_path, monkeypatch):
    real = backends.find_limit_cycle

    def flaky(amplitude, omega, **kwargs):
        if amplitude == 2.0:
            kwargs["tol"] = 1e-30  # unreachable: the shooting must report failure
        return real(amplitude, omega, **kwargs)

    monkeypatch.setattr(backends, "find_limit_cycle", flaky)
    grid = SweepGrid((1.0, 2.0), (1.0,))
    result = run_sweep(grid, tmp_path / "sweep.csv", workers=1, progress=False)
    assert result.summary()["failed"] == 1 and result.summary()["converged"] == 1
    line = _data_lines(tmp_path / "sweep.csv")[1]
    assert line.startswith("2.0,1.0,nan,nan,nan,nan,") and line.endswith(",false\n")


def test_progress_bar_on_stderr(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep_run, "PROGRESS_DELAY", 0.0)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # a bar only on a terminal
    run_sweep(SweepGrid((1.0, 2.0), (1.0,)), tmp_path / "s.csv", workers=1)
    captured = capsys.readouterr()
    assert "sweep" in captured.err and captured.out == ""


# -- execution: Dask, interruption, resume -----------------------------------------------------

def test_dask_local_cluster_equals_local_run(tmp_path, capsys):
    from distributed import LocalCluster

    grid_specs = ["--amplitude", "0:20:3", "--omega", "1,4.5,12"]
    assert main(["sweep", *grid_specs, "--out", str(tmp_path / "local"), "--workers", "2",
                 "--json"]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        assert main(["sweep", *grid_specs, "--out", str(tmp_path / "dask"), "--json",
                     "--scheduler", cluster.scheduler_address]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    summaries = [json.loads(line) for line in lines]
    assert [s["points"] for s in summaries] == [9, 9] and summaries[1]["failed"] == 0
    local = (tmp_path / "local" / "sweep.csv").read_bytes()
    assert (tmp_path / "dask" / "sweep.csv").read_bytes() == local
    assert (tmp_path / "local" / "sweep.png").is_file()


def test_killed_sweep_resumes_to_the_clean_file(tmp_path):
    specs = ["--amplitude", "1:30:30", "--omega", "0.5:10:20"]
    grid = SweepGrid.from_specs("1:30:30", "0.5:10:20")
    killed = tmp_path / "killed"
    # SIGKILL leaves the workers' unpacked FMUs behind: keep them inside tmp_path.
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    env = {**os.environ, "TMPDIR": str(scratch)}
    proc = subprocess.Popen([sys.executable, "-m", "harness", "sweep", *specs, "--out", str(killed),
                             "--workers", "2"], cwd=ROOT, start_new_session=True, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    csv = killed / "sweep.csv"
    journal = killed / "sweep.csv.partial"  # rows as they finish, merged into csv at the end
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            if journal.exists() and len(_data_lines(journal)) >= 41:
                break
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its pool: a process group we started
        proc.wait()
    assert not csv.exists()  # killed: nothing renamed into place
    _, journal_rows = storage.read_journal(journal, set(grid.points))
    partial = len(journal_rows)
    assert 40 <= partial < grid.size
    clean = run_sweep(grid, tmp_path / "clean" / "sweep.csv", workers=2, progress=False)
    resumed = run_sweep(grid, csv, workers=2, resume=True, progress=False)
    assert resumed.resumed == partial and resumed.computed == grid.size - partial
    assert csv.read_bytes() == clean.csv_path.read_bytes()
    assert not journal.exists()


def test_resume_drops_a_truncated_line(tmp_path):
    grid = SweepGrid((1.0, 5.0, 9.0), (1.0, 3.0))
    clean = run_sweep(grid, tmp_path / "clean.csv", workers=1, progress=False)
    text = clean.csv_path.read_text()
    lines = text.splitlines(keepends=True)
    cut = tmp_path / "cut.csv"
    cut.write_text("".join(lines[:3]) + lines[3][:-7])  # the last row cut mid-number
    shutil.copy(tmp_path / "clean.csv.provenance.json", tmp_path / "cut.csv.provenance.json")
    assert len(read_rows(cut)) == 2
    result = run_sweep(grid, cut, workers=1, resume=True, progress=False)
    assert (result.resumed, result.computed) == (2, 4)
    assert cut.read_text() == text
    # Resuming a complete file computes nothing and changes nothing.
    again = run_sweep(grid, cut, workers=2, resume=True, progress=False)
    assert again.computed == 0 and cut.read_text() == text
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    shutil.copy(tmp_path / "clean.csv.provenance.json", tmp_path / "other.csv.provenance.json")
    with pytest.raises(SweepError, match="not a sweep CSV"):
        run_sweep(grid, tmp_path / "other.csv", resume=True, progress=False)


# -- figures and the benchmark ------------------------------------------------------------------

FIG9_SMALL = (3, 3)


@pytest.fixture(scope="module")
def small_figures(tmp_path_factory):
    """Figs. 9-12 at small resolutions in one folder: {number: what figure_N returned}."""
    tmp_path = tmp_path_factory.mktemp("figures")
    return tmp_path, {9: figures.figure_9(tmp_path, resolution=FIG9_SMALL, workers=1),
                      10: figures.figure_10(tmp_path, resolution=4),
                      11: figures.figure_11(tmp_path, amplitudes=(5.0, 20.0), periods=2),
                      12: figures.figure_12(tmp_path, amplitudes=(16.815794530024803,),
                                            periods=1)}


def test_figures_write_png_and_csv(small_figures):
    tmp_path, results = small_figures
    fig9, fig10, fig11, fig12 = (results[n] for n in (9, 10, 11, 12))
    for result in (fig9, fig10, fig11, fig12):
        assert Path(result["png"]).is_file() and Path(result["csv"]).is_file()
    assert fig9["points"] == 9 and fig9["failed"]["ours"] == 0
    assert fig10["u0_monotonic"] is True
    assert fig11["vnet_signed_A=5"] > 0 > fig11["vnet_signed_A=20"]
    assert fig12["closed_path_1"]["paper"] == 16.82 and fig12["vnet_at_closed_path_1"] < 1e-6
    assert (tmp_path / "figure_9.csv").read_text().startswith(CSV_HEADER)
    for name in ("figure_11.csv", "figure_12.csv"):   # the time column is "time" everywhere
        assert (tmp_path / name).read_text().startswith("A,time,x,y,theta\n"), name


def test_fig9_colour_scales_are_linear_and_the_zero_contour_is_labelled(small_figures):
    """The signed v_net's colour bar is linear (an equal step of colour is an equal step of
    speed on both sides of zero) and symmetric (zero at the centre, white of RdBu_r); the
    v_net = 0 contour is drawn and named in the legend (inline labels too, where the contour
    is long enough for one).  On the 3 x 3 grid the signed v_net changes sign
    (negative at A = 20 N m, Omega = 0.5 rad/s; positive at Omega = 10.25 rad/s)."""
    from harness.paper.plots import ZERO_CONTOUR_LABEL, sweep_figure
    from harness.sweeps.run import SweepResult

    folder, _ = small_figures
    grid = SweepGrid(tuple(np.linspace(*figures.FIG9_AMPLITUDES, FIG9_SMALL[0])),
                     tuple(np.linspace(*figures.FIG9_OMEGAS, FIG9_SMALL[1])))
    result = SweepResult(grid, folder / "figure_9.csv", 0, 0, 0.0, 0)
    vnet = result.column("vnet")
    assert vnet[1, 0] < 0.0 < vnet[1, 1]
    fig = sweep_figure(result)
    try:
        meshes = [ax.collections[0] for ax in fig.axes[:2]]
        for mesh in meshes:
            norm = mesh.norm
            low, high = norm.vmin, norm.vmax
            points = np.linspace(low, high, 7)
            scaled = np.asarray(norm(points), float)
            assert scaled == pytest.approx(np.linspace(0.0, 1.0, 7), abs=1e-12)
        signed = meshes[1].norm
        reach = float(np.nanmax(np.abs(vnet)))
        assert (signed.vmin, signed.vmax) == (-reach, reach)
        assert float(signed(0.0)) == 0.5
        assert len(fig.axes[1].collections) == 2        # the mesh and the contour
        legend = fig.axes[1].get_legend()
        assert legend is not None and ZERO_CONTOUR_LABEL in [t.get_text() for t in legend.texts]
    finally:
        import matplotlib.pyplot as plt
        plt.close(fig)


def test_sweep_figures_on_the_report_page(small_figures):
    """Figs. 9-12 entered in a report as reproduce() does (record_sweep_figure): every
    number has its label and unit, and the page, opened in Chromium, shows every image,
    resolves every link and links every file of the folder (the sweep's provenance too)."""
    from harness.paper.quantities import quantity
    from harness.paper.report import Report, record_sweep_figure, write_summary_and_index
    from helpers.browser import check_folder_page, require_browser

    folder, results = small_figures
    report = Report(folder)
    for number, result in results.items():
        record_sweep_figure(report, number, result)
    for key in report.summary():
        assert quantity(key).unit and quantity(key).label, key
    write_summary_and_index(report)
    require_browser()
    page, on_disk = check_folder_page(folder)
    assert len(page.images) == 4
    assert "figure_9.csv.provenance.json" in on_disk


def test_cli_paths(tmp_path, capsys):
    assert main(["paths", "--omega", "1", "--amplitude", "5,16.82", "--out", str(tmp_path),
                 "--periods", "2", "--max-amplitude", "20", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["closed_path_amplitudes"]) == 1
    for key in ("paths_png", "closed_paths_png"):
        assert Path(result[key]).is_file()
