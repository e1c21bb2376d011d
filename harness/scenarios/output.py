"""What ``sleigh run`` writes per scenario, and the index page linking them.

Per scenario ``NAME``: ``NAME.csv`` (time and every signal of
:class:`~harness.scenarios.run.ScenarioResult`, SI units, ``%.17g``), ``NAME.png`` (heading
with theta_bar and theta_r, v_net over sliding windows, the path with its waypoints, the
torques), ``NAME.json`` (the metrics line), and with ``--animate`` ``NAME.gif`` (the sleigh moving
along its path, :func:`harness.animation.write_sleigh_gif`).  ``index.html`` links every run
of the folder (rebuilt from its ``NAME.json`` files at each write, with the GIF when there is
one) with a metrics table.

A scenario's files and the index are written to temporary names and renamed together
(:func:`harness.fileio.atomic_paths`), so an interrupted run leaves the earlier complete set.
A run without ``--animate`` that replaces an earlier animated run (``--overwrite``) removes
its ``NAME.gif``, which showed the earlier run.
"""
from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence
from urllib.parse import quote

import numpy as np

from .. import defaults
from ..errors import reports_os_errors
from ..fileio import atomic_paths, atomic_write_text, is_temporary
from ..validation import finite_json, json_default
from .run import ScenarioResult
from .spec import ANIMATION_SUFFIX, OUTPUT_SUFFIXES

__all__ = ["write_csv", "write_plot", "write_outputs", "write_index", "index_page", "folder_runs",
           "output_paths", "existing_output", "metrics_line", "window_vnet", "METRIC_COLUMNS",
           "OUTPUT_SUFFIXES", "INDEX_NAME", "write_animation", "animation_path"]

#: The metrics shown in index.html and the CLI's text table, in order.
METRIC_COLUMNS = ("amplitude", "heading_final", "settling_time", "overshoot", "vnet_final",
                  "peak_heading_torque", "waypoint_times", "energy")


def metrics_line(metrics: Mapping[str, Any]) -> str:
    """The metrics as one JSON line (non-finite numbers as null)."""
    return json.dumps(finite_json(dict(metrics)), separators=(",", ":"), allow_nan=False,
                      default=json_default)


def write_csv(path: Path, result: ScenarioResult) -> Path:
    names = list(result.signals)
    data = np.column_stack([result.run.time] + [result.signals[n] for n in names])
    np.savetxt(path, data, delimiter=",", fmt="%.17g", header=",".join([defaults.TIME_COLUMN] + names),
               comments="")
    return path


def window_vnet(time: np.ndarray, x: np.ndarray, y: np.ndarray, period: float) -> np.ndarray:
    """Net speed (12) over the sliding window [t - T, t] [m/s] (x, y linearly interpolated
    at t - T; NaN for t < T)."""
    start = time - period
    x0, y0 = np.interp(start, time, x), np.interp(start, time, y)
    v = np.hypot(x - x0, y - y0) / period
    v[start < time[0]] = math.nan
    return v


def write_plot(path: Path, result: ScenarioResult) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, t = result.signals, result.run.time
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    a, b, c, d = axes.ravel()
    a.plot(t, s["theta"], lw=0.6, color="0.6", label=r"$\theta$")
    a.plot(t, s["theta_mean"], lw=1.4, label=r"$\bar\theta$ (period mean)")
    if np.any(np.isfinite(s["theta_reference"])):
        a.plot(t, s["theta_reference"], "--", lw=1.2, label=r"$\theta_r$")
    a.set(xlabel="t (s)", ylabel="heading (rad)", title=f"{result.scenario.name}: heading")
    a.legend(fontsize=8)
    b.plot(t, window_vnet(t, s["x"], s["y"], result.scenario.period), lw=1.2)
    target = result.metrics.get("vnet_target")
    if target is not None:
        b.axhline(target, ls="--", color="0.4", lw=1, label="target")
        b.legend(fontsize=8)
    b.set(xlabel="t (s)", ylabel=r"$v_{net}$ over [t-T, t] (m/s)", title="net speed (12)")
    reference_path = result.scenario.reference_path
    if reference_path is not None:
        px, py = reference_path.path.samples()
        c.plot(px, py, "--", lw=1.0, color="k", label=f"reference ({reference_path.type})")
    plan = result.scenario.plan
    if plan is not None:
        from matplotlib.patches import Circle

        for k, (ox, oy, r) in enumerate(plan.obstacles):
            c.add_patch(Circle((ox, oy), r, facecolor="0.8", edgecolor="0.3", lw=1,
                               label="obstacle" if k == 0 else None))
            if plan.clearance > 0.0:
                c.add_patch(Circle((ox, oy), r + plan.clearance, fill=False, ls=":", lw=0.8,
                                   edgecolor="0.3", label="clearance" if k == 0 else None))
        c.plot(*plan.start[:2], "o", ms=6, color="tab:green", label="start")
        c.plot(*plan.goal[:2], "*", ms=11, color="tab:red", label="goal")
    c.plot(s["x"], s["y"], lw=0.6, color="0.6", label="path")
    c.plot(s["x_mean"], s["y_mean"], lw=1.2, label="period mean")
    if result.waypoints:
        wx, wy = zip(*result.waypoints)
        c.plot(wx, wy, "s", ms=7, mfc="none", label="waypoints")
    c.set(xlabel="x (m)", ylabel="y (m)", title="path", aspect="equal")
    c.legend(fontsize=8)
    d.plot(t, s["torque"], lw=0.5, color="0.6", label=r"$\tau$ (total)")
    d.plot(t, s["heading_torque"], lw=1.2, label=r"$T_I$ (heading)")
    d.set(xlabel="t (s)", ylabel="torque (N m)", title="torques")
    d.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100, format="png")
    plt.close(fig)
    return path


INDEX_NAME = "index.html"


def output_paths(directory: Path, name: str) -> list[Path]:
    """NAME.csv, NAME.png and NAME.json in ``directory``."""
    return [directory / f"{name}{suffix}" for suffix in OUTPUT_SUFFIXES]


def animation_path(directory: Path, name: str) -> Path:
    """NAME.gif in ``directory``."""
    return directory / f"{name}{ANIMATION_SUFFIX}"


def write_animation(path: Path, result: ScenarioResult) -> Path:
    """The sleigh moving along its path (:func:`harness.animation.write_sleigh_gif`):
    at most ``defaults.ANIMATION_FRAMES`` frames at ``defaults.ANIMATION_FPS``."""
    from .. import defaults
    from ..animation import write_sleigh_gif

    s = result.signals
    scenario = result.scenario
    reference = None
    if scenario.reference_path is not None:
        reference = np.column_stack(scenario.reference_path.path.samples())
    return write_sleigh_gif(path, result.run.time, s["x"], s["y"], s["theta"], s["phi"],
                            b=scenario.plant.wheel_offset, reference_path=reference,
                            obstacles=scenario.plan.obstacles if scenario.plan is not None else (),
                            fps=defaults.ANIMATION_FPS, max_frames=defaults.ANIMATION_FRAMES,
                            title=scenario.name)


def existing_output(directory: Path, names: Sequence[str]) -> Path | None:
    """The first output file (NAME.gif included) of one of the scenarios ``names`` already
    in ``directory``."""
    for name in names:
        for path in output_paths(directory, name) + [animation_path(directory, name)]:
            if path.exists() or path.is_symlink():
                return path
    return None


@reports_os_errors
def write_outputs(directory: Path, result: ScenarioResult, *, animate: bool = False) -> list[Path]:
    """NAME.csv, NAME.png and NAME.json of one scenario (and NAME.gif if ``animate``), and
    ``index.html`` rebuilt for the folder, committed together
    (:func:`harness.fileio.atomic_paths`): an interrupted or failed write leaves the folder's
    earlier complete files as they were.  Without ``animate``, an earlier NAME.gif (of the
    run replaced) is removed after the commit."""
    directory.mkdir(parents=True, exist_ok=True)
    name = result.scenario.name
    paths = output_paths(directory, name)
    gif = animation_path(directory, name)
    finals = paths + ([gif] if animate else []) + [directory / INDEX_NAME]
    line = metrics_line(result.metrics)
    with atomic_paths(finals) as temporaries:
        csv_tmp, png_tmp, json_tmp = temporaries[:3]
        write_csv(csv_tmp, result)
        write_plot(png_tmp, result)
        if animate:
            write_animation(temporaries[3], result)
        json_tmp.write_text(line + "\n")
        runs = folder_runs(directory)
        runs[name] = json.loads(line)
        animated = _animated(directory, runs) - {name} | ({name} if animate else set())
        temporaries[-1].write_text(index_page(runs.values(), animated))
    if not animate:
        gif.unlink(missing_ok=True)
    return paths + ([gif] if animate else [])


def _animated(directory: Path, runs: Iterable[str]) -> set[str]:
    """The runs of ``runs`` that have a NAME.gif in ``directory``."""
    return {name for name in runs if animation_path(directory, name).is_file()}


def folder_runs(directory: Path) -> dict[str, dict[str, Any]]:
    """The metrics of every run in ``directory`` by name, sorted by name: each ``NAME.json``
    that holds a JSON object whose ``name`` is NAME (other JSON files are not runs)."""
    runs: dict[str, dict[str, Any]] = {}
    for path in sorted(directory.glob("*.json")):
        if is_temporary(path.name) or not path.is_file():
            continue
        try:
            metrics = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            continue
        if isinstance(metrics, dict) and metrics.get("name") == path.stem:
            runs[path.stem] = metrics
    return runs


def _cell(value: Any) -> str:
    if value is None:
        return "&ndash;"
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else "&ndash;"
    if isinstance(value, list):
        return ", ".join(f"{v:.5g}" for v in value) or "&ndash;"
    return html.escape(str(value))


def index_page(results: Iterable[Mapping[str, Any]], animated: Iterable[str] = ()) -> str:
    """The HTML of ``index.html``: one row per scenario (metrics, links to its CSV, PNG
    and JSON, and GIF for the names in ``animated``), then the plots (and animations)."""
    animated = set(animated)
    head = "".join(f"<th>{html.escape(c)}</th>" for c in ("name",) + METRIC_COLUMNS + ("files",))
    rows, figures = [], []
    for metrics in results:
        name = html.escape(str(metrics["name"]))
        link = quote(str(metrics["name"]))
        cells = "".join(f"<td>{_cell(metrics.get(c))}</td>" for c in METRIC_COLUMNS)
        extensions = ("csv", "png", "json") + (("gif",) if metrics["name"] in animated else ())
        links = " ".join(f'<a href="{link}.{ext}">{ext}</a>' for ext in extensions)
        rows.append(f"<tr><td>{name}</td>{cells}<td>{links}</td></tr>")
        figures.append(f'<h2 id="{name}">{name}</h2><img src="{link}.png" alt="{name}">')
        if metrics["name"] in animated:
            figures.append(f'<img src="{link}.gif" alt="{name}: animation">')
    return ("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>sleigh run</title>"
            "<style>body{font-family:sans-serif}table{border-collapse:collapse}"
            "td,th{border:1px solid #999;padding:3px 6px;text-align:right}</style></head><body>"
            "<h1>Scenarios</h1><p>SI units: rad, s, m/s, N m, J. settling_time: 2 % of the last "
            "reference step, from its time; overshoot: fraction of that step.</p>"
            f"<table><tr>{head}</tr>{''.join(rows)}</table>{''.join(figures)}</body></html>\n")


@reports_os_errors
def write_index(directory: Path) -> Path:
    """``index.html`` rebuilt from the runs in ``directory`` (:func:`folder_runs`),
    atomically."""
    runs = folder_runs(directory)
    return atomic_write_text(directory / INDEX_NAME,
                             index_page(runs.values(), _animated(directory, runs)))
