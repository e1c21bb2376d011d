"""The paper's Figures 9-12 (Section 7): sweeps, steady paths and closed paths, each written
as a CSV and a PNG into a folder, with the numbers the report compares with the paper."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .. import defaults, validation
from ..analysis.limit_cycle import find_limit_cycle, sample_cycle, steady_path_pieces
from ..errors import InputError, reports_os_errors
from ..fileio import atomic_path, atomic_paths
from ..fmu.plant import open_plant
from ..sweeps.closed_paths import closed_path_amplitudes
from ..sweeps.run import run_sweep
from ..sweeps.spec import SweepGrid
from .plots import masked, plot_paths, plot_sweep

__all__ = ["figure_9", "figure_10", "figure_11", "figure_12", "PAPER_CLOSED_PATH_AMPLITUDES",
           "FIG9_AMPLITUDES", "FIG9_OMEGAS", "FIG9_RESOLUTION"]

#: Paper values (Section 7): amplitudes of the closed paths at Omega = 1.
PAPER_CLOSED_PATH_AMPLITUDES = (16.82, 175.4)
#: Fig. 9 grid: A = 0:40:41, Omega = 0.5:20:40.
FIG9_AMPLITUDES = (0.0, 40.0)
FIG9_OMEGAS = (0.5, 20.0)
FIG9_RESOLUTION = (41, 40)
#: Fig. 10: A in [0, 1000] at Omega = 15.5.
FIG10_OMEGA = 15.5
FIG10_MAX_AMPLITUDE = 1000.0
#: The continued branch of Fig. 10 starts here [N m] (A = 0 is the rest point, where the
#: branch's tangent is degenerate: the yaw rate's multiplier is exactly 1).
FIG10_MIN_AMPLITUDE = 0.1
#: Fig. 11 amplitudes at Omega = 1 and the periods shown after the 4 T transient.
FIG11_AMPLITUDES = (5.0, 10.0, 16.82, 20.0)
FIG11_SETTLE_PERIODS = defaults.TRANSIENT_PERIODS
FIG11_PERIODS = defaults.PATH_PERIODS
#: At most this many points of each Fig. 11 path are drawn (every k-th sample; the CSV has
#: them all): at 10 000 periods a period is under a pixel wide, and the plot's memory stays
#: bounded.
FIG11_PLOT_POINTS = 100_000


def _finite_max(values: Iterable[float]) -> float | None:
    finite = [v for v in values if math.isfinite(v)]
    return max(finite) if finite else None


@reports_os_errors
def figure_9(out_dir: str | Path, resolution: tuple[int, int] = FIG9_RESOLUTION, *,
             fmu_path: str | Path | None = None, workers: int | None = None,
             progress: bool = False) -> dict:
    """Fig. 9: u_0 and signed v_net over A in [0, 40] x Omega in [0.5, 20].

    Writes ``figure_9.csv`` (sweep columns) and ``figure_9.png`` in ``out_dir``;
    ``resolution = (n_A, n_Omega)`` (default 41 x 40, the full grid, a few seconds).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n_a, n_w = resolution
    grid = SweepGrid(tuple(np.linspace(*FIG9_AMPLITUDES, n_a)), tuple(np.linspace(*FIG9_OMEGAS, n_w)))
    result = run_sweep(grid, out / "figure_9.csv", workers=workers, fmu_path=fmu_path, overwrite=True,
                       progress=progress)
    plot_sweep(result, out / "figure_9.png",
               "Fig. 9: exact limit cycles from rest (Newton shooting through the FMU)")
    u0, vnet = masked(result, "u0"), masked(result, "vnet")
    return {"png": str(out / "figure_9.png"), "csv": str(out / "figure_9.csv"),
            "points": grid.size, "failed": {"ours": result.failed, "paper": None,
                                            "note": "grid points whose shooting did not converge"},
            "u0_max": float(np.nanmax(u0)), "vnet_max": float(np.nanmax(vnet)),
            "vnet_min": float(np.nanmin(vnet)), "wall_time_s": result.wall_time,
            "max_multiplier": _finite_max(r.max_multiplier for r in result.rows)}


@reports_os_errors
def figure_10(out_dir: str | Path, resolution: int = 201, *,
              fmu_path: str | Path | None = None) -> dict:
    """Fig. 10: u_0 and v_net over A in [FIG10_MIN_AMPLITUDE, 1000] N m at Omega = 15.5 rad/s,
    the exact curves of the continued branch of limit cycles
    (:func:`harness.analysis.continuation.continue_limit_cycle`, its arclength steps at most
    ``1000 / (resolution - 1)``).

    Writes ``figure_10.csv`` (the branch, one row per point) and ``figure_10.png``; reports
    whether u_0 increases monotonically with A (the paper says it does), the zeros of the
    signed v_net (located to 1e-11 in A) and the extrema of v_net (Newton's ``dv/ds = 0``).
    """
    from ..analysis.continuation import branch_csv, continue_limit_cycle
    from .plots import plot_branch

    resolution = validation.integer(resolution, "resolution", InputError, 2)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    branch = continue_limit_cycle("amplitude", FIG10_MIN_AMPLITUDE, FIG10_MAX_AMPLITUDE,
                                  forcing_frequency=FIG10_OMEGA, fmu_path=fmu_path,
                                  max_step=FIG10_MAX_AMPLITUDE / (resolution - 1))
    with atomic_paths([out / "figure_10.csv", out / "figure_10.png"]) as (csv_temporary, png_temporary):
        Path(csv_temporary).write_text(branch_csv(branch))
        plot_branch(branch, png_temporary, with_u0=True,
                    title="Fig. 10: $\\Omega$ = 15.5 rad/s (continuation)")
    u0 = np.array([p.u0 for p in branch.points])
    last = branch.points[-1]
    return {"png": str(out / "figure_10.png"), "csv": str(out / "figure_10.csv"),
            "points": len(branch.points), "failed": 0 if branch.reached_stop else 1,
            "u0_monotonic": bool(np.all(np.diff(u0) > 0.0)),
            "u0_at_max_amplitude": float(last.u0), "vnet_at_max_amplitude": float(last.vnet_signed),
            "vnet_sign_changes_near": [z.parameter for z in branch.vnet_zeros],
            "vnet_extrema": [[e.parameter, e.vnet] for e in branch.vnet_extrema],
            "wall_time_s": branch.wall_time}


def _write_rows(stream, block: np.ndarray) -> None:
    for row in block.tolist():
        stream.write(",".join(repr(v) for v in row) + "\n")


def _write_long_csv(path: Path, header: Sequence[str], blocks: Iterable[np.ndarray]) -> None:
    with atomic_path(path) as temporary, open(temporary, "w") as stream:
        stream.write(",".join(header) + "\n")
        for block in blocks:
            _write_rows(stream, block)


@reports_os_errors
def figure_11(out_dir: str | Path, amplitudes: Sequence[float] = FIG11_AMPLITUDES,
              forcing_frequency: float = 1.0, *, periods: int = FIG11_PERIODS,
              fmu_path: str | Path | None = None, png_name: str = "figure_11.png",
              csv_name: str = "figure_11.csv") -> dict:
    """Fig. 11: steady paths from rest for ``t >= 4 T`` (``periods`` periods shown).

    Writes a long CSV ``A,time,x,y,theta`` and a PNG with one panel per amplitude; returns
    the exact cycle's signed v_net for each amplitude (``vnet_signed_A=...``).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result: dict = {"png": str(out / png_name), "csv": str(out / csv_name)}
    panels = []
    with open_plant(fmu_path) as plant, \
            atomic_paths([out / csv_name, out / png_name]) as (csv_temporary, png_temporary):
        with open(csv_temporary, "w") as stream:
            stream.write(f"A,{defaults.TIME_COLUMN},x,y,theta\n")
            samples = periods * defaults.SAMPLES_PER_PERIOD + 1
            stride = -(-samples // FIG11_PLOT_POINTS)   # ceil
            for a in amplitudes:
                # Streamed: the CSV gets each piece as it is sampled; the plot keeps every
                # stride-th sample of x and y (and the last).
                xs, ys, index = [], [], 0
                for piece in steady_path_pieces(a, forcing_frequency, periods, plant=plant,
                                                settle_periods=FIG11_SETTLE_PERIODS,
                                                samples_per_period=defaults.SAMPLES_PER_PERIOD):
                    _write_rows(stream, np.column_stack([np.full(piece.t.size, a), piece.t,
                                                         piece.x, piece.y, piece.theta]))
                    kept = slice((-index) % stride, None, stride)
                    xs.append(piece.x[kept].copy())
                    ys.append(piece.y[kept].copy())
                    index += piece.t.size
                    last = (piece.x[-1:].copy(), piece.y[-1:].copy())
                if (index - 1) % stride:
                    xs.append(last[0])
                    ys.append(last[1])
                cycle = find_limit_cycle(a, forcing_frequency, plant=plant, with_hb_error=False)
                panels.append((f"A = {a:g}, $\\Omega$ = {forcing_frequency:g}: $v_{{net}}$ = {cycle.vnet_signed:.4g} m/s",
                               np.concatenate(xs), np.concatenate(ys)))
                result[f"vnet_signed_A={a:g}"] = cycle.vnet_signed
        plot_paths(panels, png_temporary,
                   f"Fig. 11: paths from rest for t $\\geq$ {FIG11_SETTLE_PERIODS}T ({periods} periods)")
    return result


@reports_os_errors
def figure_12(out_dir: str | Path, forcing_frequency: float = 1.0,
              max_amplitude: float = defaults.CLOSED_PATH_MAX_AMPLITUDE, *,
              fmu_path: str | Path | None = None, periods: int = 3,
              amplitudes: Sequence[float] | None = None, png_name: str = "figure_12.png",
              csv_name: str = "figure_12.csv") -> dict:
    """Fig. 12: the closed paths, at every A in (0, max_amplitude] where the signed v_net
    vanishes (found by :func:`closed_path_amplitudes` unless ``amplitudes`` is given).

    Each path is drawn on the exact limit cycle for ``periods`` periods (it retraces
    itself).  Writes a long CSV ``A,time,x,y,theta`` and a PNG; returns the amplitudes with
    the paper's values for comparison and the closure gap ``|displacement| / T`` there.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result: dict = {"png": str(out / png_name), "csv": str(out / csv_name)}
    panels, blocks = [], []
    with open_plant(fmu_path) as plant:
        found = tuple(amplitudes) if amplitudes is not None else closed_path_amplitudes(
            forcing_frequency, max_amplitude, plant=plant)
        for k, a in enumerate(found):
            cycle = find_limit_cycle(a, forcing_frequency, plant=plant, with_hb_error=False)
            samples = sample_cycle(plant, a, forcing_frequency, cycle.initial_state, periods=periods)
            panels.append((f"A = {a:.6f}, $\\Omega$ = {forcing_frequency:g} (on the limit cycle)",
                           samples.x, samples.y))
            blocks.append(np.column_stack([np.full(samples.t.size, a), samples.t, samples.x,
                                           samples.y, samples.theta]))
            paper = (PAPER_CLOSED_PATH_AMPLITUDES[k]
                     if forcing_frequency == 1.0 and k < len(PAPER_CLOSED_PATH_AMPLITUDES) else None)
            result[f"closed_path_{k + 1}"] = {"ours": a, "paper": paper,
                                              "note": "zero of the signed v_net, Omega = "
                                                      f"{forcing_frequency:g} (continuation, Brent to 1e-11 in A)"}
            result[f"vnet_at_closed_path_{k + 1}"] = cycle.vnet
    result["amplitudes"] = list(found)
    _write_long_csv(out / csv_name, ("A", defaults.TIME_COLUMN, "x", "y", "theta"), blocks)
    if panels:
        with atomic_path(out / png_name) as png_temporary:
            plot_paths(panels, png_temporary, "Fig. 12: closed paths ($v_{net}$ = 0)")
    return result
