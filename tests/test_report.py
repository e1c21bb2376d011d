"""`sleigh reproduce` (Figures 2-8 here; 9-12 are covered by test_sweeps.py):
every file written, and the numbers checked against the paper and against
each other by independent routes."""
from __future__ import annotations

import json
import math

import pytest

from harness.paper.report import reproduce


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    report = reproduce(out, include_sweeps=False, quiet=True)
    return out, report, json.loads((out / "summary.json").read_text())


def test_every_figure_has_its_png_and_csv(summary):
    out, report, _ = summary
    names = {png for png, _, _ in report.figures}
    assert names == {f"figure_{n}.png" for n in range(2, 9)}
    for png, csv, _ in report.figures:
        assert (out / png).stat().st_size > 10_000, png
    # every CSV (figure_2b.csv too) names its time column "time", as every writer does
    for csv in sorted(out.glob("*.csv")):
        assert csv.read_text().split("\n", 1)[0].split(",")[0] == "time", csv.name
    page = (out / "index.html").read_text()
    assert all(f'src="figure_{n}.png"' in page for n in range(2, 9))


def test_every_number_has_a_label_and_a_unit(summary):
    """summary.json and index.html give every key its label and SI unit (never a bare key
    with a blank unit cell); they come from the one table, harness.paper.quantities."""
    from harness.paper.quantities import quantity

    out, _, s = summary
    page = (out / "index.html").read_text()
    for key, entry in s.items():
        known = quantity(key)
        assert known.label and known.unit, key
        if isinstance(entry, dict):
            assert (entry["label"], entry["unit"]) == (known.label, known.unit), key
        assert f"<code>{key}</code>" in page, key
    # a unit is a unit: (18) is a power (twice the period mean of tau omega - c u^2)
    assert s["hb.energy_balance"]["unit"] == "W"
    assert s["hb.u_c"]["unit"] == "m/s" and s["hb.A_w"]["unit"] == "rad/s"


def test_results_page_in_a_browser(summary):
    """index.html opened in headless Chromium over HTTP: every image loads, every local link
    answers 200, the console shows no error, and every file of the folder is linked (the
    CSVs behind each figure, figure_2b.csv included, summary.json, turn.gif)."""
    from helpers.browser import check_folder_page, require_browser

    require_browser()
    out, report, s = summary
    page, on_disk = check_folder_page(out)
    assert {"figure_2b.csv", "summary.json"} <= on_disk
    assert len(page.images) == len(report.figures) + len(report.animations)
    for key, entry in s.items():
        if isinstance(entry, dict):
            assert entry["label"] in page.text, key


def test_the_full_results_page_in_a_browser():
    """The repository's own results/index.html, written by ``./build.sh reproduce`` (all of
    Figs. 2-12, turn.gif; .ci/run runs it before the tests), checked as above.  Skipped when
    results/ is absent or older than the report's code, except under
    SLEIGH_REQUIRE_BROWSER=1 (.ci/run), where it must be there and current."""
    import os

    from harness import defaults
    from helpers.browser import REQUIRE_VARIABLE, check_folder_page, require_browser
    from helpers.paths import ROOT

    require_browser()
    out = ROOT / defaults.REPRODUCE_OUT
    sources = [*(ROOT / "harness" / "paper").glob("*.py"), ROOT / "harness" / "animation.py"]
    newest = max(path.stat().st_mtime for path in sources)
    problem = None
    if not (out / "index.html").is_file():
        problem = f"no {out}/index.html (./build.sh reproduce writes it)"
    elif (out / "index.html").stat().st_mtime < newest:
        problem = (f"{out}/index.html is older than the report's code (harness/paper/, "
                   "harness/animation.py): re-run ./build.sh reproduce")
    if problem is not None:
        if os.environ.get(REQUIRE_VARIABLE) == "1":
            pytest.fail(f"{problem}; {REQUIRE_VARIABLE}=1 requires it")
        pytest.skip(problem)
    page, on_disk = check_folder_page(out)
    assert {f"figure_{n}.png" for n in range(2, 13)} | {"turn.gif", "figure_2b.csv"} <= on_disk
    assert len(page.images) == 12
    summary = json.loads((out / "summary.json").read_text())
    for key, entry in summary.items():
        if isinstance(entry, dict):
            assert entry["label"] in page.text and entry["unit"], key


def test_the_turn_is_animated(summary):
    """turn.gif: an animated GIF (Pillow, no ffmpeg) of the Section 6 turn, 150 frames over
    the 300 s, 80 ms each, looping, shown on the page."""
    from PIL import Image, ImageChops

    out, report, _ = summary
    assert report.animations == [("turn.gif", report.animations[0][1])]
    with Image.open(out / "turn.gif") as gif:
        assert gif.format == "GIF" and gif.is_animated and gif.n_frames == 150
        assert gif.info["loop"] == 0 and gif.info["duration"] == 80   # ms
        gif.seek(0)
        first = gif.convert("RGB")
        gif.seek(gif.n_frames - 1)
        last = gif.convert("RGB")
    assert ImageChops.difference(first, last).getbbox() is not None   # the sleigh moved
    assert '<img src="turn.gif"' in (out / "index.html").read_text()


# Typed in from the paper (table after (16e), Section 5), not taken from harness.report.
PAPER_HB = {"u_c": 0.6341, "A_u": 0.1103, "B_u": 0.1071, "A_w": 0.2069, "B_w": -0.7689}
PAPER_FEEDFORWARD = {"A": -1.1403, "u_c": 0.2106, "A_u": 0.0466, "B_u": 0.0208, "A_w": -0.0400,
                     "B_w": 0.4571}


def test_harmonic_balance_table_matches_the_paper(summary):
    _, _, s = summary
    for key, paper in PAPER_HB.items():
        assert s[f"hb.{key}"]["paper"] == paper, key
        assert round(s[f"hb.{key}"]["ours"], 4) == paper, key


def test_feedforward_table_matches_the_paper(summary):
    """Section 5; the paper's A_u and B_w are truncated, not rounded (0.046650, 0.457188)."""
    _, _, s = summary
    for key, paper in PAPER_FEEDFORWARD.items():
        assert s[f"feedforward.{key}"]["paper"] == paper, key
        assert s[f"feedforward.{key}"]["ours"] == pytest.approx(paper, abs=1e-4), key
    assert round(s["feedforward.A"]["ours"], 4) == -1.1403


def test_sweep_figures_use_the_requested_fmu(tmp_path, monkeypatch):
    """reproduce(fmu_path=...) hands the FMU to Figs. 9-12 too, not only to Figs. 2-8."""
    from harness.paper import figures as sweeps, report as report_module

    seen = {}

    def fake(number):
        def figure(out_dir, **kwargs):
            seen[number] = kwargs.get("fmu_path")
            return {"png": str(out_dir / f"figure_{number}.png"),
                    "csv": str(out_dir / f"figure_{number}.csv")}
        return figure

    for number in (9, 10, 11, 12):
        monkeypatch.setattr(sweeps, f"figure_{number}", fake(number))
    report = report_module.Report(tmp_path)
    report_module._sweeps(report, "/some/other.fmu")
    assert seen == {n: "/some/other.fmu" for n in (9, 10, 11, 12)}
    assert [png for png, _, _ in report.figures] == [f"figure_{n}.png" for n in (9, 10, 11, 12)]


def test_windowed_vnet_of_a_long_run_equals_the_shooting_limit_cycle(summary):
    """Two independent routes to v_net* for A = -1.1403: the displacement
    over one period after 200 s of plain simulation (12), and Newton
    shooting on the period map.  They must agree once the transient died."""
    _, _, s = summary
    assert s["feedforward.vnet_window_at_200s"]["ours"] == pytest.approx(
        s["feedforward.vnet_simulated"]["ours"], abs=1e-7)
    assert abs(s["feedforward.vnet_simulated"]["ours"] - 0.2) < 1e-3


def test_stroboscopic_energy_is_constant_on_the_limit_cycle(summary):
    _, _, s = summary
    assert s["fig2.strobe_energy_spread"]["ours"] < 1e-8


def test_turn_summary(summary):
    _, _, s = summary
    assert abs(s["turn.heading_before_turn"]["ours"]) < 0.02
    assert abs(s["turn.heading_final"]["ours"] - math.pi / 2) < 0.02
    assert 50.0 < s["turn.settling_time"]["ours"] < 120.0
