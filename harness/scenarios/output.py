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

Why this module is long: the figure, the files' one commit (from a run of this process or
from a worker's bytes) and the index page share the metric table and the file names, which
must not drift apart.
"""
from __future__ import annotations

import contextlib
import html
import io
import json
import math
import os
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, Callable, Iterable, Mapping, Sequence
from urllib.parse import quote

import numpy as np

from .. import defaults
from ..errors import reports_os_errors
from ..paper.quantities import Quantity
from ..fileio import atomic_paths, atomic_write_text, is_temporary
from ..validation import finite_json, json_default
from .run import ScenarioResult
from .spec import ANIMATION_SUFFIX, OUTPUT_SUFFIXES

__all__ = ["write_csv", "write_plot", "write_outputs", "render_outputs", "commit_outputs",
           "RenderedOutputs", "write_index", "index_page", "folder_runs",
           "output_paths", "existing_output", "metrics_line", "window_vnet", "path_view", "METRICS",
           "METRIC_COLUMNS", "OUTPUT_SUFFIXES", "INDEX_NAME", "write_animation", "animation_path"]

#: Every key of a metrics line (but ``name``) with its label and SI unit: the one table
#: index.html's column heads come from (``1``: a ratio; ``count``: a number of things;
#: ``text``: messages).
METRICS: dict[str, Quantity] = {
    "amplitude": Quantity("A: feedforward amplitude of τ = A sin Ωt", "N m"),
    "heading_final": Quantity("θ̄ at the end (period-mean heading)", "rad"),
    "settling_time": Quantity("settling time: 2 % of the last reference step, from its time",
                              "s"),
    "overshoot": Quantity("overshoot, as a fraction of the last reference step", "1"),
    "vnet_final": Quantity("v_net (12) over the last period", "m/s"),
    "peak_heading_torque": Quantity("max |T_I|: peak heading torque", "N m"),
    "waypoint_times": Quantity("times the waypoints were reached", "s"),
    "energy": Quantity("work of the rotor's motor ∫ τ_m φ̇ dt", "J"),
    "dissipated": Quantity("energy dissipated ∫ c u² dt", "J"),
    "waypoints_reached": Quantity("waypoints reached", "count"),
    "waypoints_total": Quantity("waypoints given", "count"),
    "amplitude_final": Quantity("A at the end (speed loop)", "N m"),
    "vnet_target": Quantity("v_net asked for ([forcing] vnet)", "m/s"),
    "warnings": Quantity("warnings of the run (harmonic-balance truncation)", "text"),
    "cross_track_rms": Quantity("cross-track error of (x̄, ȳ) from the path, RMS over t ≥ T", "m"),
    "cross_track_max": Quantity("cross-track error of (x̄, ȳ) from the path, max |e| over t ≥ T",
                                "m"),
    "arrival_time": Quantity("arrival: (x̄, ȳ) first within the acceptance radius of the goal",
                             "s"),
    "goal_error": Quantity("closest approach of (x̄, ȳ) to the goal", "m"),
    "goal_heading_error": Quantity("θ̄ minus the goal heading at the closest approach", "rad"),
    "min_clearance": Quantity("least distance of (x, y) from an obstacle's edge", "m"),
    "path_length": Quantity("length of the planned path", "m"),
    "planning_time": Quantity("planning time (wall clock)", "s"),
    "plan_iterations": Quantity("RRT* iterations", "count"),
    "turning_radius": Quantity("turning radius planned with", "m"),
}

#: The metrics shown in index.html (then any of the others a run has) and the CLI's text
#: table, in order.
METRIC_COLUMNS = ("amplitude", "heading_final", "settling_time", "overshoot", "vnet_final",
                  "peak_heading_torque", "waypoint_times", "energy")


def metrics_line(metrics: Mapping[str, Any]) -> str:
    """The metrics as one JSON line (non-finite numbers as null)."""
    return json.dumps(finite_json(dict(metrics)), separators=(",", ":"), allow_nan=False,
                      default=json_default)


#: Rows formatted by one ``%`` operation (the CSV's text, a block at a time).
CSV_BLOCK_ROWS = 4096


def write_csv(destination: Path | BinaryIO, result: ScenarioResult) -> Path | BinaryIO:
    """NAME.csv into ``destination`` (a path or a binary stream): a header line, then one
    line per sample, every value ``%.17g`` (``np.savetxt``'s text, formatted a block of rows
    per ``%`` operation rather than a row at a time: 40 % of the time)."""
    names = list(result.signals)
    data = np.column_stack([result.run.time] + [result.signals[n] for n in names])
    row = ",".join(["%.17g"] * data.shape[1]) + "\n"
    with contextlib.ExitStack() as stack:
        stream = (destination if not isinstance(destination, (str, Path))
                  else stack.enter_context(open(destination, "wb")))
        stream.write((",".join([defaults.TIME_COLUMN] + names) + "\n").encode())
        for start in range(0, data.shape[0], CSV_BLOCK_ROWS):
            block = data[start:start + CSV_BLOCK_ROWS]
            stream.write(((row * block.shape[0]) % tuple(block.ravel().tolist())).encode())
    return destination


def window_vnet(time: np.ndarray, x: np.ndarray, y: np.ndarray, period: float) -> np.ndarray:
    """Net speed (12) over the sliding window [t - T, t] [m/s] (x, y linearly interpolated
    at t - T; NaN for t < T)."""
    start = time - period
    x0, y0 = np.interp(start, time, x), np.interp(start, time, y)
    v = np.hypot(x - x0, y - y0) / period
    v[start < time[0]] = math.nan
    return v


#: The margin of the path panel's view around the waypoints and the path to the last of
#: them: this fraction of the region's size, and at least PATH_VIEW_MIN_MARGIN [m].
PATH_VIEW_MARGIN = 0.1
PATH_VIEW_MIN_MARGIN = 1.0


def path_view(time: np.ndarray, x: np.ndarray, y: np.ndarray,
              waypoints: Sequence[tuple[float, float]], reached_times: Sequence[float]
              ) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """The limits ``(xlim, ylim)`` [m] of the path panel, or None to show the whole path.

    Once every waypoint is reached the heading law gives ``T_I = 0`` and the sleigh runs on
    under the feedforward alone for the rest of ``duration`` (at 0.2 m/s, 60 m in 300 s),
    which would squash the waypoints into a corner.  Then the view is the waypoints and the
    path up to the time the last one was reached, plus a margin (:data:`PATH_VIEW_MARGIN`
    of its size, at least :data:`PATH_VIEW_MIN_MARGIN`); the rest of the path is still drawn
    (dashed, leaving the view) and the legend says where it ends.  None when not every
    waypoint was reached, or when the whole path fits in that view anyway."""
    if not waypoints or len(reached_times) < len(waypoints):
        return None
    until = time <= reached_times[-1]
    wx, wy = (np.array([p[k] for p in waypoints], float) for k in (0, 1))
    xs, ys = np.concatenate([x[until], wx]), np.concatenate([y[until], wy])
    low, high = np.array([xs.min(), ys.min()]), np.array([xs.max(), ys.max()])
    margin = max(PATH_VIEW_MARGIN * float(np.max(high - low)), PATH_VIEW_MIN_MARGIN)
    low, high = low - margin, high + margin
    if x.min() >= low[0] and x.max() <= high[0] and y.min() >= low[1] and y.max() <= high[1]:
        return None
    return (float(low[0]), float(high[0])), (float(low[1]), float(high[1]))


#: The figure's margins and gaps (fractions of the 11 x 7.5 in figure): room for the tick
#: labels, the titles and the legend beside the path panel (up to 42 characters a line).
PLOT_MARGINS = {"left": 0.07, "right": 0.98, "bottom": 0.07, "top": 0.95, "wspace": 0.45,
                "hspace": 0.3}


#: The titles' height (axes fraction): where matplotlib's automatic placement puts them when
#: no tick label sits above a panel, as here; given, it skips that placement's layout of every
#: tick label (the same pixels, about a sixth of the figure's time).
TITLE_Y = 1.0


_PANELS = threading.local()


def _scenario_panels():
    """This thread's figure for the scenarios' plots and its four panels, emptied after
    each plot (:func:`_empty_panel`).

    Drawn again rather than made anew a plot: one Agg canvas and renderer, whose caches of
    text metrics and parsed mathtext then hit, and panels that keep their tick objects
    (making ticks, text and lines was a third of a plot).  The bytes are those of a new
    figure a plot (a test holds them).  A plain ``Figure``, not pyplot's: no global figure
    manager to register with and close."""
    panels = getattr(_PANELS, "panels", None)
    if panels is None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        figure = Figure(figsize=(11, 7.5))
        FigureCanvasAgg(figure)
        panels = _PANELS.panels = (figure, tuple(figure.subplots(2, 2).ravel()))
    return panels


def _new_canvas_after_fork() -> None:
    """In a forked child: the inherited plot figure gets a canvas of its own, hence a
    renderer and mathtext parser of its own.  The parent's hold FreeType faces reading
    their font files through file descriptors the processes share (one file offset: two
    processes drawing glyphs at once read each other's bytes, "FT_Load_Glyph failed:
    invalid outline"); matplotlib itself empties its font cache in a forked child."""
    panels = getattr(_PANELS, "panels", None)
    if panels is not None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(panels[0])


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_new_canvas_after_fork)


def _empty_panel(ax) -> None:
    """``ax`` as :meth:`Figure.subplots` made it, for what :func:`_draw_panels` changes:
    no lines, patches, texts, legend, titles or axis labels; automatic limits, aspect and
    colour cycle.  It keeps its ticks (their number and text are set again at each draw)."""
    for artist in (*ax.lines, *ax.patches, *ax.collections, *ax.texts):
        artist.remove()
    legend = ax.get_legend()
    if legend is not None:
        legend.remove()
    ax.set_title("", y=TITLE_Y)
    ax.set_xlabel("")
    ax.set_ylabel("")
    ax.set_aspect("auto", adjustable="box")
    ax.set_autoscale_on(True)
    ax.relim()   # the data limits of no artist
    ax.set_prop_cycle(None)


def write_plot(destination: Path | BinaryIO, result: ScenarioResult) -> Path | BinaryIO:
    """NAME.png into ``destination`` (a path or a binary stream)."""
    figure, panels = _scenario_panels()
    try:
        _draw_panels(figure, panels, result)
        # PNG compression level 1: the same pixels, a third of the encoder's time of the
        # default 6
        figure.savefig(destination, dpi=100, format="png", pil_kwargs={"compress_level": 1})
    except BaseException:
        del _PANELS.panels   # a plot cut short, in whatever state: the next gets a new figure
        raise
    for ax in panels:
        _empty_panel(ax)
    return destination


def _draw_panels(fig, panels, result: ScenarioResult) -> None:
    """A scenario's plot on the figure ``fig`` and its four empty ``panels``."""
    s, t = result.signals, result.run.time
    a, b, c, d = panels
    a.plot(t, s["theta"], lw=0.6, color="0.6", label=r"$\theta$")
    a.plot(t, s["theta_mean"], lw=1.4, label=r"$\bar\theta$ (period mean)")
    if np.any(np.isfinite(s["theta_reference"])):
        a.plot(t, s["theta_reference"], "--", lw=1.2, label=r"$\theta_r$")
    a.set(xlabel="t (s)", ylabel="heading (rad)")
    a.set_title(f"{result.scenario.name}: heading", y=TITLE_Y)
    a.legend(fontsize=8)
    b.plot(t, window_vnet(t, s["x"], s["y"], result.scenario.period), lw=1.2)
    target = result.metrics.get("vnet_target")
    if target is not None:
        b.axhline(target, ls="--", color="0.4", lw=1, label="target")
        b.legend(fontsize=8)
    b.set(xlabel="t (s)", ylabel=r"$v_{net}$ over [t-T, t] (m/s)")
    b.set_title("net speed (12)", y=TITLE_Y)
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
    reached = result.metrics.get("waypoint_times") or []
    view = path_view(t, s["x"], s["y"], result.waypoints, reached)
    during = t <= reached[-1] if view is not None else np.ones(t.size, bool)
    c.plot(s["x"][during], s["y"][during], lw=0.6, color="0.6", label="path")
    c.plot(s["x_mean"][during], s["y_mean"][during], lw=1.2, color="C0", label="period mean")
    if view is not None:
        after = t >= reached[-1]
        c.plot(s["x_mean"][after], s["y_mean"][after], lw=1.0, ls="--", color="C0",
               label=f"after the last waypoint (t ≥ {reached[-1]:g} s, $T_I$ = 0):\n"
                     f"leaves the view, ends at ({s['x'][-1]:.3g}, {s['y'][-1]:.3g}) m")
    if result.waypoints:
        wx, wy = zip(*result.waypoints)
        c.plot(wx, wy, "s", ms=7, mfc="none", color="C1", label="waypoints")
    c.set(xlabel="x (m)", ylabel="y (m)")
    c.set_title("path", y=TITLE_Y)
    if view is not None:
        c.set(xlim=view[0], ylim=view[1])
    c.set_aspect("equal", adjustable="datalim" if view is None else "box")
    # beside the panel: the equal-aspect path leaves room there, and it hides no waypoint
    c.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    d.plot(t, s["torque"], lw=0.5, color="0.6", label=r"$\tau$ (total)")
    d.plot(t, s["heading_torque"], lw=1.2, label=r"$T_I$ (heading)")
    d.set(xlabel="t (s)", ylabel="torque (N m)")
    d.set_title("torques", y=TITLE_Y)
    d.legend(fontsize=8)
    # Fixed margins, not tight_layout: the same room for every run (the path legend beside its
    # panel included), without tight_layout's extra draw of every text (40 % of the figure).
    fig.subplots_adjust(**PLOT_MARGINS)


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


@dataclass(frozen=True)
class RenderedOutputs:
    """One scenario's files, made but not written: ``files`` maps each suffix
    (:data:`OUTPUT_SUFFIXES`, and ``.gif`` when animated) to the file's bytes, ``line`` is
    the metrics line.  Made where the run ran (a worker process of ``sleigh run --jobs``),
    written by :func:`commit_outputs`."""

    name: str
    line: str
    files: dict[str, bytes]

    def commit(self, directory: Path) -> list[Path]:
        """:func:`commit_outputs` into ``directory``."""
        return commit_outputs(directory, self)


@reports_os_errors
def render_outputs(result: ScenarioResult, *, animate: bool = False) -> RenderedOutputs:
    """NAME.csv, NAME.png and NAME.json of one scenario (and NAME.gif if ``animate``) as
    bytes (:class:`RenderedOutputs`)."""
    files: dict[str, bytes] = {}
    for suffix, write in ((".csv", write_csv), (".png", write_plot)):
        stream = io.BytesIO()
        write(stream, result)
        files[suffix] = stream.getvalue()
    line = metrics_line(result.metrics)
    files[".json"] = (line + "\n").encode()
    if animate:
        with tempfile.TemporaryDirectory(prefix="sleigh-gif-") as folder:
            files[ANIMATION_SUFFIX] = write_animation(Path(folder) / "run.gif", result).read_bytes()
    return RenderedOutputs(result.scenario.name, line, files)


def _commit(directory: Path, name: str, line: str,
            writers: Mapping[str, Callable[[Path], Any]]) -> list[Path]:
    """Each file of one scenario written by its writer (by suffix) into a temporary, and
    ``index.html`` rebuilt for the folder, committed together
    (:func:`harness.fileio.atomic_paths`): an interrupted or failed write leaves the folder's
    earlier complete files as they were.  Without an animation, an earlier NAME.gif (of the
    run replaced) is removed after the commit."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = output_paths(directory, name)
    gif = animation_path(directory, name)
    animated = ANIMATION_SUFFIX in writers
    files = paths + ([gif] if animated else [])
    with atomic_paths(files + [directory / INDEX_NAME]) as temporaries:
        for path, temporary in zip(files, temporaries):
            writers[path.suffix](temporary)
        runs = folder_runs(directory)
        runs[name] = json.loads(line)
        shown = _animated(directory, runs) - {name} | ({name} if animated else set())
        temporaries[-1].write_text(index_page(runs.values(), shown))
    if not animated:
        gif.unlink(missing_ok=True)
    return files


@reports_os_errors
def commit_outputs(directory: Path, rendered: RenderedOutputs) -> list[Path]:
    """Write one scenario's :class:`RenderedOutputs` and ``index.html`` rebuilt for the
    folder, committed together (see :func:`write_outputs`)."""
    return _commit(directory, rendered.name, rendered.line,
                   {suffix: (lambda path, data=data: path.write_bytes(data))
                    for suffix, data in rendered.files.items()})


@reports_os_errors
def write_outputs(directory: Path, result: ScenarioResult, *, animate: bool = False) -> list[Path]:
    """NAME.csv, NAME.png and NAME.json of one scenario (and NAME.gif if ``animate``), each
    written straight into its temporary (nothing is held in memory), and ``index.html``
    rebuilt for the folder, committed together (:func:`harness.fileio.atomic_paths`): an
    interrupted or failed write leaves the folder's earlier complete files as they were.
    Without ``animate``, an earlier NAME.gif (of the run replaced) is removed after the
    commit.  The files are byte for byte those of :func:`render_outputs`."""
    line = metrics_line(result.metrics)
    writers: dict[str, Callable[[Path], Any]] = {
        ".csv": lambda path: write_csv(path, result),
        ".png": lambda path: write_plot(path, result),
        ".json": lambda path: path.write_text(line + "\n"),
    }
    if animate:
        writers[ANIMATION_SUFFIX] = lambda path: write_animation(path, result)
    return _commit(directory, result.scenario.name, line, writers)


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
        return ("; " if any(isinstance(v, str) for v in value) else ", ").join(
            html.escape(v) if isinstance(v, str) else f"{v:.5g}" for v in value) or "&ndash;"
    return html.escape(str(value))


def _head(key: str) -> str:
    known = METRICS[key]
    return (f"<th>{html.escape(known.label)} ({html.escape(known.unit)})<br>"
            f"<code>{html.escape(key)}</code></th>")


def index_page(results: Iterable[Mapping[str, Any]], animated: Iterable[str] = ()) -> str:
    """The HTML of ``index.html``: one row per scenario (metrics under their labels and
    units from :data:`METRICS`, links to its CSV, PNG and JSON, and GIF for the names in
    ``animated``), then the plots (and animations)."""
    results = list(results)
    animated = set(animated)
    present = {key for metrics in results for key in metrics}
    columns = METRIC_COLUMNS + tuple(k for k in METRICS if k not in METRIC_COLUMNS and k in present)
    head = ("<th>scenario</th>" + "".join(_head(c) for c in columns) + "<th>files</th>")
    rows, figures = [], []
    for metrics in results:
        name = html.escape(str(metrics["name"]))
        link = html.escape(quote(str(metrics["name"])))
        cells = "".join(f"<td>{_cell(metrics.get(c))}</td>" for c in columns)
        extensions = ("csv", "png", "json") + (("gif",) if metrics["name"] in animated else ())
        links = " ".join(f'<a href="{link}.{ext}">{ext}</a>' for ext in extensions)
        rows.append(f"<tr><td>{name}</td>{cells}<td>{links}</td></tr>")
        figures.append(f'<h2 id="{name}">{name}</h2><img src="{link}.png" alt="{name}">')
        if metrics["name"] in animated:
            figures.append(f'<img src="{link}.gif" alt="{name}: animation">')
    return ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>sleigh run</title>"
            "<link rel=\"icon\" href=\"data:,\">"
            "<style>body{font-family:sans-serif}table{border-collapse:collapse}"
            "td,th{border:1px solid #999;padding:3px 6px;text-align:right}"
            "th{font-weight:normal;font-size:90%}code{color:#666}img{max-width:100%}</style>"
            "</head><body><h1>Scenarios</h1><p>SI units. Each run's CSV holds every signal "
            "(time in s), its JSON the metrics line.</p>"
            f"<table><tr>{head}</tr>{''.join(rows)}</table>{''.join(figures)}</body></html>\n")


@reports_os_errors
def write_index(directory: Path) -> Path:
    """``index.html`` rebuilt from the runs in ``directory`` (:func:`folder_runs`),
    atomically."""
    runs = folder_runs(directory)
    return atomic_write_text(directory / INDEX_NAME,
                             index_page(runs.values(), _animated(directory, runs)))
