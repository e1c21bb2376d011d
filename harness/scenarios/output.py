"""What ``sleigh run`` writes per scenario, and the index page linking them.

Per scenario ``NAME``: ``NAME.csv`` (time and every signal of
:class:`~harness.scenarios.run.ScenarioResult`, SI units, ``%.17g``), ``NAME.png`` (heading
with theta_bar and theta_r, v_net over sliding windows, the path with its waypoints, the
torques), ``NAME.json`` (the metrics line).  ``index.html`` links them all with a metrics table.
"""
from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import reports_os_errors
from ..validation import finite_json, json_default
from .run import ScenarioResult

__all__ = ["write_csv", "write_plot", "write_outputs", "write_index", "metrics_line",
           "window_vnet", "METRIC_COLUMNS"]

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
    np.savetxt(path, data, delimiter=",", fmt="%.17g", header=",".join(["time"] + names),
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
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


@reports_os_errors
def write_outputs(directory: Path, result: ScenarioResult) -> list[Path]:
    """NAME.csv, NAME.png and NAME.json of one scenario in ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    name = result.scenario.name
    json_path = directory / f"{name}.json"
    json_path.write_text(metrics_line(result.metrics) + "\n")
    return [write_csv(directory / f"{name}.csv", result),
            write_plot(directory / f"{name}.png", result), json_path]


def _cell(value: Any) -> str:
    if value is None:
        return "&ndash;"
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else "&ndash;"
    if isinstance(value, list):
        return ", ".join(f"{v:.5g}" for v in value) or "&ndash;"
    return html.escape(str(value))


@reports_os_errors
def write_index(directory: Path, results: Sequence[Mapping[str, Any]]) -> Path:
    """``index.html``: one row per scenario (metrics, links to its CSV, PNG and JSON), then
    the plots."""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in ("name",) + METRIC_COLUMNS + ("files",))
    rows, figures = [], []
    for metrics in results:
        name = html.escape(str(metrics["name"]))
        cells = "".join(f"<td>{_cell(metrics.get(c))}</td>" for c in METRIC_COLUMNS)
        links = " ".join(f'<a href="{name}.{ext}">{ext}</a>' for ext in ("csv", "png", "json"))
        rows.append(f"<tr><td>{name}</td>{cells}<td>{links}</td></tr>")
        figures.append(f'<h2 id="{name}">{name}</h2><img src="{name}.png" alt="{name}">')
    page = ("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>sleigh run</title>"
            "<style>body{font-family:sans-serif}table{border-collapse:collapse}"
            "td,th{border:1px solid #999;padding:3px 6px;text-align:right}</style></head><body>"
            "<h1>Scenarios</h1><p>SI units: rad, s, m/s, N m, J. settling_time: 2 % of the last "
            "reference step, from its time; overshoot: fraction of that step.</p>"
            f"<table><tr>{head}</tr>{''.join(rows)}</table>{''.join(figures)}</body></html>\n")
    path = directory / "index.html"
    path.write_text(page)
    return path
