"""Reproduce the paper: every figure (PNG + the CSV behind it), every number
beside the paper's value (summary.json), and an index.html showing both.

Figures 2-8 come from this module; 9-12 from :mod:`harness.paper.figures`.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time as wallclock
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import defaults
from ..animation import write_sleigh_gif
from ..analysis.feedforward import solve_feedforward
from ..analysis.harmonic_balance import energy_balance, solve_harmonic_balance
from ..errors import InputError, OutputError, reports_os_errors
from ..fileio import atomic_write_text
from ..interrupts import raise_pending
from ..simulation.open_loop import Trajectory, simulate_open_loop
from ..validation import json_default
from . import plots
from .page import write_index
from .quantities import quantity

# The paper's published numbers (Sections 4-7).
PAPER_HB = {"u_c": 0.6341, "A_u": 0.1103, "B_u": 0.1071, "A_w": 0.2069, "B_w": -0.7689}
PAPER_FEEDFORWARD = {"A": -1.1403, "u_c": 0.2106, "A_u": 0.0466, "B_u": 0.0208, "A_w": -0.0400,
                     "B_w": 0.4571}


@dataclass
class Comparison:
    """One reproduced number beside the paper's."""
    name: str
    ours: float | int | None
    paper: float | int | str | None
    unit: str = ""
    note: str = ""
    label: str = ""


@dataclass
class Report:
    """What reproduce() produced."""
    out_dir: Path
    comparisons: list[Comparison] = field(default_factory=list)
    figures: list[tuple[str, str, str]] = field(default_factory=list)  # (png, csv, caption)
    animations: list[tuple[str, str]] = field(default_factory=list)  # (gif, caption)
    extra: dict[str, Any] = field(default_factory=dict)

    def add(self, name: str, ours, paper=None, note: str = "") -> None:
        """One number beside the paper's; its label and unit come from
        :data:`harness.paper.quantities.QUANTITIES` (``KeyError`` for an unknown name)."""
        known = quantity(name)
        self.comparisons.append(Comparison(name, ours, paper, known.unit, note, known.label))

    def summary(self) -> dict[str, Any]:
        return {c.name: {"ours": c.ours, "paper": c.paper, "unit": c.unit, "note": c.note,
                         "label": c.label}
                for c in self.comparisons} | self.extra


SAMPLES_PER_PERIOD = 128  # so that the stroboscopic points t0 + kT are samples


def open_loop_run(amplitude: float, forcing_frequency: float, periods: int,
                  fmu_path=None) -> Trajectory:
    """A run from rest under A sin(Omega t) (N m, rad/s), sampled every T/128."""
    period = 2.0 * math.pi / forcing_frequency
    return simulate_open_loop(amplitude, forcing_frequency, periods * period,
                              period / SAMPLES_PER_PERIOD,
                              fmu_path=fmu_path)


def windowed_vnet(run: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """v_net*(t2) of (12): |displacement over [t2 - T, t2]| / T, for every
    sample t2 >= T of a run from :func:`open_loop_run`.  Returns (t2, v_net*)."""
    n = SAMPLES_PER_PERIOD
    period = run.time[n] - run.time[0]
    return run.time[n:], np.hypot(run.x[n:] - run.x[:-n], run.y[n:] - run.y[:-n]) / period


def _write_csv(path: Path, columns: dict[str, np.ndarray]) -> Path:
    data = np.column_stack([np.asarray(v, float) for v in columns.values()])
    np.savetxt(path, data, delimiter=",", header=",".join(columns), comments="", fmt="%.10g")
    return path


# -- the figures ----------------------------------------------------------------

def _hb_and_open_loop(report: Report, fmu_path) -> None:
    """Section 3-4: Figs. 2, 3, 4, the HB table, e of (17)."""
    from ..analysis.limit_cycle import find_limit_cycle

    out = report.out_dir
    amplitude, omega = 2.0, 1.0
    sol = solve_harmonic_balance(amplitude, omega)
    for key, paper in PAPER_HB.items():
        report.add(f"hb.{key}", getattr(sol, key), paper, note="A = 2, Omega = 1, K = 1")
    report.add("hb.iterations", sol.iterations, 4, note="Newton from a quasi-linear guess")
    report.add("hb.energy_balance", energy_balance(sol), 0.0, "(18)-(19)")

    run = open_loop_run(amplitude, omega, periods=16, fmu_path=fmu_path)  # ~100 s
    t, energy = run.time, run.kinetic_energy
    n = SAMPLES_PER_PERIOD
    strobe = np.arange(0, len(t), n)
    strobe = strobe[t[strobe] >= 50.0]
    _write_csv(out / "figure_2.csv", {defaults.TIME_COLUMN: t, "kinetic_energy": energy})
    _write_csv(out / "figure_2b.csv", {defaults.TIME_COLUMN: t[strobe], "kinetic_energy": energy[strobe]})
    plots.figure_2(out / "figure_2.png", t, energy, t[strobe], energy[strobe])
    report.figures.append(("figure_2.png", "figure_2.csv",
                           "Fig. 2: kinetic energy from rest, A = 2, Omega = 1; (b) at t0 + kT"))
    report.add("fig2.strobe_energy_spread", float(np.ptp(energy[strobe[-5:]])), "constant",
               "peak-to-peak of L(t0 + kT) over the last 5 periods")

    cols = {name: getattr(run, name) for name in ("u", "omega", "theta", "x", "y")}
    _write_csv(out / "figure_3.csv", {defaults.TIME_COLUMN: t, **cols})
    plots.figure_3(out / "figure_3.png", t, title="A = 2, $\\Omega$ = 1 from rest", **cols)
    report.figures.append(("figure_3.png", "figure_3.csv",
                           "Fig. 3: u, omega, theta and the path, A = 2, Omega = 1"))

    phase = np.linspace(0.0, 2.0 * math.pi / omega, 400)
    _write_csv(out / "figure_4.csv", {defaults.TIME_COLUMN: t, "u": cols["u"], "omega": cols["omega"]})
    plots.figure_4(out / "figure_4.png", cols["u"], cols["omega"], sol.u(phase), sol.w(phase),
                   "A = 2, $\\Omega$ = 1")
    report.figures.append(("figure_4.png", "figure_4.csv",
                           "Fig. 4: (u, omega) from rest (dashed) and the HB limit cycle (solid)"))

    cycle = find_limit_cycle(amplitude, omega, fmu_path=fmu_path)
    report.add("hb.error_e", cycle.hb_error, 8.6e-3,
               "(17) against the exact limit cycle (Newton shooting through the FMU)")
    report.add("limit_cycle.u0", cycle.u0, None, "A = 2, Omega = 1")
    report.add("limit_cycle.vnet", cycle.vnet, None, "A = 2, Omega = 1")
    report.add("limit_cycle.max_multiplier", cycle.max_multiplier, None,
               "Floquet; not in the paper")


def _feedforward(report: Report, fmu_path) -> None:
    """Section 5: the feedforward solution, Figs. 5 and 6."""
    from ..analysis.limit_cycle import find_limit_cycle

    out = report.out_dir
    omega = 1.0
    sol = solve_feedforward(0.2, omega)
    report.add("feedforward.A", sol.amplitude, PAPER_FEEDFORWARD["A"], "v_net = 0.2, Omega = 1")
    for key in ("u_c", "A_u", "B_u", "A_w", "B_w"):
        report.add(f"feedforward.{key}", getattr(sol, key), PAPER_FEEDFORWARD[key])
    report.add("feedforward.iterations", sol.iterations, 9, note="depends on the initial guess")
    cycle = find_limit_cycle(sol.amplitude, omega, fmu_path=fmu_path)
    report.add("feedforward.vnet_simulated", cycle.vnet, 0.20049,
               "exact limit cycle; the paper's value came from a finite simulation window")
    report.add("feedforward.error", abs(sol.vnet_predicted - cycle.vnet), 4.9e-4, "(24)")

    run = open_loop_run(sol.amplitude, omega, periods=32, fmu_path=fmu_path)
    t = run.time
    cols = {name: getattr(run, name) for name in ("u", "omega", "theta", "x", "y")}
    _write_csv(out / "figure_5.csv", {defaults.TIME_COLUMN: t, **cols})
    plots.figure_3(out / "figure_5.png", t, title=f"A = {sol.amplitude:.4f}, $\\Omega$ = 1 from rest",
                   **cols)
    report.figures.append(("figure_5.png", "figure_5.csv",
                           "Fig. 5: feedforward A = -1.1403 from rest: u, omega, theta, path"))
    t2, vnet_star = windowed_vnet(run)
    error = np.abs(sol.vnet_predicted - vnet_star)
    _write_csv(out / "figure_6.csv", {defaults.TIME_COLUMN: t2, "vnet_star": vnet_star, "error": error})
    plots.figure_6(out / "figure_6.png", t2, error, "A = -1.1403, $\\Omega$ = 1")
    report.figures.append(("figure_6.png", "figure_6.csv",
                           "Fig. 6: error e_v(t2) of (24) between HB v_net and the simulated one"))
    report.add("feedforward.vnet_window_at_200s", float(np.interp(200.0, t2, vnet_star)), 0.20049,
               "v_net* of (12) over the period ending at t2 = 200 s")


#: The animation of the paper's turn (Section 6): one frame per 2 s of the 300 s, each shown
#: 80 ms (GIF counts in hundredths of a second: 12.5 frames per second, a 12 s loop); a frame
#: costs about 20 ms of CPU (3 s for the 150, on an idle core).
TURN_ANIMATION = "turn.gif"
TURN_ANIMATION_FRAMES = 150
TURN_ANIMATION_FPS = 12.5
TURN_ANIMATION_CAPTION = ("The turn of Figs. 7-8 animated: the sleigh (body, knife edge, rotor "
                          "with its spoke at θ + φ) and the path of its centre of mass")


def _turn(report: Report, fmu_path) -> None:
    """Section 6: the turn, Figs. 7 and 8, and its animation turn.gif."""
    from ..simulation.turn import TurnConfig, run_turn

    out = report.out_dir
    config = TurnConfig(fmu_path=fmu_path)
    result = run_turn(config)
    report.add("turn.heading_before_turn", result.heading_before_turn, 0.0)
    report.add("turn.heading_final", result.heading_final, math.pi / 2)
    report.add("turn.settling_time", result.settling_time, 90.0, "2% of the step")
    report.add("turn.peak_integral_torque", result.peak_integral_torque,
               "small beside |A| = 1.14")
    report.add("turn.vnet", result.vnet, 0.2, "after settling")
    t = np.asarray(result.time)
    period = config.period
    x, y = np.asarray(result.x), np.asarray(result.y)
    mask = t >= t[0] + period
    vnet_t = t[mask]
    vnet = np.hypot(x[mask] - np.interp(vnet_t - period, t, x),
                    y[mask] - np.interp(vnet_t - period, t, y)) / period
    _write_csv(out / "figure_7.csv", {defaults.TIME_COLUMN: t, "theta": result.theta, "theta_mean": result.theta_mean,
                                      "x": x, "y": y})
    plots.figure_7(out / "figure_7.png", t, np.asarray(result.theta), np.asarray(result.theta_mean),
                   vnet_t, vnet, config.vnet, x, y, config.turn_time)
    report.figures.append(("figure_7.png", "figure_7.csv",
                           "Fig. 7: the turn, K_I = 0.003: heading, v_net, path"))
    _write_csv(out / "figure_8.csv", {defaults.TIME_COLUMN: t, "integral_torque": result.integral_torque,
                                      "torque": result.torque})
    plots.figure_8(out / "figure_8.png", t, np.asarray(result.integral_torque),
                   np.asarray(result.torque))
    report.figures.append(("figure_8.png", "figure_8.csv",
                           "Fig. 8: integral-control torque T_I and the total input torque"))
    write_sleigh_gif(out / TURN_ANIMATION, t, x, y, np.asarray(result.theta),
                     np.asarray(result.phi), b=defaults.WHEEL_OFFSET,
                     max_frames=TURN_ANIMATION_FRAMES, fps=TURN_ANIMATION_FPS,
                     title=f"the turn: θ_r = 0 → π/2 at t = {config.turn_time:g} s")
    report.animations.append((TURN_ANIMATION, TURN_ANIMATION_CAPTION))


#: The captions of Figs. 9-12 on the page.
SWEEP_CAPTIONS = {
    9: "Fig. 9: u_0 and signed v_net over A <= 40, Omega <= 20",
    10: "Fig. 10: u_0 and v_net for A <= 1000 at Omega = 15.5",
    11: "Fig. 11: steady paths for A = 5, 10, 16.82, 20 at Omega = 1",
    12: "Fig. 12: closed paths where v_net vanishes, Omega = 1",
}


def record_sweep_figure(report: Report, number: int, result: dict[str, Any]) -> None:
    """Enter what :func:`harness.paper.figures.figure_9` ... ``figure_12`` returned into the
    report: its numbers (``fig9.KEY``; compared with the paper's when it gives one) and its
    PNG with its CSV."""
    for key, value in result.items():
        if key in ("png", "csv"):
            continue
        if isinstance(value, dict) and "ours" in value:
            report.add(f"fig{number}.{key}", value["ours"], value.get("paper"),
                       value.get("note", ""))
        else:
            quantity(f"fig{number}.{key}")   # every key has its label and unit
            report.extra[f"fig{number}.{key}"] = value
    report.figures.append((Path(result["png"]).name, Path(result["csv"]).name,
                           SWEEP_CAPTIONS[number]))


def _sweeps(report: Report, fmu_path) -> None:
    """Section 7: Figs. 9-12 (resolution chosen to finish in about a minute)."""
    from . import figures

    for number in SWEEP_CAPTIONS:
        result = getattr(figures, f"figure_{number}")(report.out_dir, fmu_path=fmu_path)
        record_sweep_figure(report, number, result)


#: Files that mark a folder as a previous ``reproduce`` output (which it may replace).
REPRODUCE_MARKERS = ("summary.json", "index.html")


def _checked_out(out_dir: str | Path) -> Path:
    """The output folder: not empty text, and either absent, empty, or a previous output
    (never the current directory or any other folder that holds something else)."""
    if not str(out_dir).strip():
        raise InputError("out must name a folder, got ''")
    out = Path(out_dir)
    if out.exists():
        if not out.is_dir():
            raise InputError(f"out {str(out_dir)!r} exists and is not a folder")
        entries = list(out.iterdir())
        if entries and not all((out / name).is_file() for name in REPRODUCE_MARKERS):
            raise InputError(f"out {str(out_dir)!r} holds other files (no summary.json and "
                             "index.html of a previous reproduce); give a new or empty folder")
        if Path.cwd().resolve().is_relative_to(out.resolve()):
            raise InputError(f"out {str(out_dir)!r} contains the current directory")
    return out


def _swap_in(staging: Path, out: Path) -> None:
    """Replace ``out`` by the finished ``staging`` folder (the old one removed after)."""
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        os.rename(out, old / out.name)
        os.rename(staging, out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(staging, out)


@reports_os_errors
def reproduce(out_dir: str | Path = defaults.REPRODUCE_OUT, fmu_path: str | Path | None = None,
              include_sweeps: bool = True, quiet: bool = False) -> Report:
    """Compute every figure and number of the paper into ``out_dir``.

    Written into a temporary folder beside ``out_dir`` and swapped in only when complete,
    so a failed or interrupted run leaves the previous output as it was (never a mix).
    ``out_dir`` must be absent, empty, or a previous output (InputError otherwise).
    """
    out = _checked_out(out_dir)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{out}: cannot create its folder ({exc.strerror or exc})") from None
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.new-", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(staging, 0o777 & ~umask)
    try:
        report = _reproduce_into(staging, fmu_path, include_sweeps, quiet)
        raise_pending()  # an interrupt a finaliser swallowed: the previous output stays
        _swap_in(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    report.out_dir = out
    return report


def _reproduce_into(out: Path, fmu_path: str | Path | None, include_sweeps: bool,
                    quiet: bool) -> Report:
    report = Report(out)
    started = wallclock.perf_counter()
    tasks: list[tuple[str, Callable[[], None]]] = [
        ("harmonic balance, Figs. 2-4", lambda: _hb_and_open_loop(report, fmu_path)),
        ("feedforward, Figs. 5-6", lambda: _feedforward(report, fmu_path)),
        ("heading control, Figs. 7-8", lambda: _turn(report, fmu_path)),
    ]
    if include_sweeps:
        tasks.append(("sweeps and closed paths, Figs. 9-12", lambda: _sweeps(report, fmu_path)))
    for _label, task in _progress(tasks, quiet):
        task()
    report.extra["wall_time_s"] = wallclock.perf_counter() - started
    write_summary_and_index(report)
    return report


def write_summary_and_index(report: Report) -> tuple[Path, Path]:
    """``summary.json`` (every number) and then ``index.html`` (which links every file)."""
    summary = atomic_write_text(report.out_dir / "summary.json",
                                json.dumps(report.summary(), indent=2, default=json_default))
    return summary, write_index(report)


def _progress(tasks, quiet: bool):
    """Iterate the tasks under a progress bar on standard error (only on a terminal: no
    carriage-return updates in a log)."""
    import sys

    from tqdm import tqdm

    bar = tqdm(tasks, desc="reproduce", unit="task", file=sys.stderr,
               disable=quiet or not sys.stderr.isatty())
    for label, task in bar:
        raise_pending()  # a Ctrl-C a finaliser swallowed: no further task
        bar.set_postfix_str(label)
        yield label, task
