"""Matplotlib figures of the paper's Figures 2-8 (Agg backend, PNG files).

Each function takes plain arrays and a path, draws one figure in the
paper's layout and writes it; nothing here computes physics.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Sequence



import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

if TYPE_CHECKING:
    from ..sweeps.run import SweepResult

_DPI = 110


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=_DPI)
    plt.close(fig)
    return path


def figure_2(path: Path, time: np.ndarray, kinetic_energy: np.ndarray,
             strobe_time: np.ndarray, strobe_energy: np.ndarray) -> Path:
    """(a) kinetic energy L(t), J; (b) L(t0 + kT) for t >= 50 s."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.plot(time, kinetic_energy, lw=1)
    a.set(xlabel="t (s)", ylabel="kinetic energy $\\mathcal{L}$ (J)", title="(a)")
    b.plot(strobe_time, strobe_energy, "o", ms=3)
    b.set(xlabel="t = t$_0$ + kT (s)", ylabel="$\\mathcal{L}(t_0 + kT)$ (J)", title="(b)")
    b.ticklabel_format(useOffset=False)
    return _save(fig, path)


def figure_3(path: Path, time: np.ndarray, u: np.ndarray, omega: np.ndarray,
             theta: np.ndarray, x: np.ndarray, y: np.ndarray, title: str) -> Path:
    """(a) u, (b) omega, (c) theta over time, (d) the x-y path."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, signal, label, tag in ((axes[0, 0], u, "u (m/s)", "(a)"),
                                   (axes[0, 1], omega, "$\\omega$ (rad/s)", "(b)"),
                                   (axes[1, 0], theta, "$\\theta$ (rad)", "(c)")):
        ax.plot(time, signal, lw=1)
        ax.set(xlabel="t (s)", ylabel=label, title=tag)
    d = axes[1, 1]
    d.plot(x, y, lw=1)
    d.set(xlabel="x (m)", ylabel="y (m)", title="(d) path")
    d.set_aspect("equal", adjustable="datalim")
    fig.suptitle(title)
    return _save(fig, path)


def figure_4(path: Path, u: np.ndarray, omega: np.ndarray, hb_u: np.ndarray,
             hb_omega: np.ndarray, title: str) -> Path:
    """Trajectory in the (u, omega) plane from rest (dashed) and the
    harmonic-balance limit cycle (solid)."""
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.plot(u, omega, "--", lw=0.8, label="simulation from rest (FMU)")
    ax.plot(hb_u, hb_omega, "-", lw=2, label="harmonic balance (16)")
    ax.set(xlabel="u (m/s)", ylabel="$\\omega$ (rad/s)", title=title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def figure_6(path: Path, t2: np.ndarray, error: np.ndarray, title: str) -> Path:
    """Error |v_net - v_net*(t2)| of (24) over the end time t2 of the window."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.semilogy(t2, np.maximum(error, 1e-16), lw=1)
    ax.set(xlabel="$t_2$ (s)", ylabel="$e_v$ (m/s)", title=title)
    return _save(fig, path)


def figure_7(path: Path, time: np.ndarray, theta: np.ndarray, theta_mean: np.ndarray,
             vnet_time: np.ndarray, vnet: np.ndarray, vnet_target: float,
             x: np.ndarray, y: np.ndarray, turn_time: float) -> Path:
    """Turn: (a) heading and its period mean, (b) v_net, (c) the path."""
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(14, 4))
    a.plot(time, theta, lw=0.7, label="$\\theta$")
    a.plot(time, theta_mean, lw=2, label="period mean")
    a.axvline(turn_time, color="grey", ls=":")
    a.set(xlabel="t (s)", ylabel="heading (rad)", title="(a)")
    a.legend(fontsize=8)
    b.plot(vnet_time, vnet, lw=1)
    b.axhline(vnet_target, color="grey", ls=":", label=f"target {vnet_target}")
    b.set(xlabel="t (s)", ylabel="$v_{net}$ (m/s)", title="(b)")
    b.legend(fontsize=8)
    c.plot(x, y, lw=1)
    c.set(xlabel="x (m)", ylabel="y (m)", title="(c) path")
    c.set_aspect("equal", adjustable="datalim")
    return _save(fig, path)


def figure_8(path: Path, time: np.ndarray, integral_torque: np.ndarray,
             torque: np.ndarray) -> Path:
    """(a) the integral-control torque T_I, (b) the total input torque."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8))
    a.plot(time, integral_torque, lw=1)
    a.set(xlabel="t (s)", ylabel="$T_I$ (N m)", title="(a)")
    b.plot(time, torque, lw=0.7)
    b.set(xlabel="t (s)", ylabel="$-I_r\\ddot\\phi$ (N m)", title="(b)")
    return _save(fig, path)


def masked(result: "SweepResult", name: str) -> np.ndarray:
    values = result.column(name)
    converged = result.column("converged").astype(bool)
    return np.where(converged, values, np.nan)


def signed_norm(values: np.ndarray):
    """The colour scale of a signed quantity (Fig. 9's v_net): linear, symmetric about zero
    (zero at the centre of a diverging map), covering ``max |values|``.

    Not a two-slope norm: with unequal halves the colour bar's ticks are unevenly spaced and
    the same colour step means different speeds on either side of zero."""
    from matplotlib.colors import Normalize

    finite = np.abs(values[np.isfinite(values)])
    reach = float(finite.max()) if finite.size and finite.max() > 0.0 else 1.0
    return Normalize(vmin=-reach, vmax=reach)


#: The label of Fig. 9's v_net = 0 contour (the closed paths of Fig. 12 lie on it).
ZERO_CONTOUR_LABEL = "$v_{net}$ = 0 (closed paths)"


def sweep_figure(result: "SweepResult", title: str = ""):
    """The matplotlib figure of :func:`plot_sweep` (None for a single point)."""
    from matplotlib.lines import Line2D

    amplitudes = np.array(result.grid.amplitudes)
    omegas = np.array(result.grid.omegas)
    u0, vnet = masked(result, "u0"), masked(result, "vnet")
    failed = ~result.column("converged").astype(bool)
    if amplitudes.size > 1 and omegas.size > 1:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
        panels = ((axes[0], u0, "(a) $u_0$ (m/s)", "viridis"),
                  (axes[1], vnet, "(b) signed $v_{net}$ (m/s)", "RdBu_r"))
        for ax, values, label, cmap in panels:
            signed = cmap == "RdBu_r"
            norm = signed_norm(values) if signed else None
            mesh = ax.pcolormesh(omegas, amplitudes, values, shading="nearest", cmap=cmap, norm=norm)
            fig.colorbar(mesh, ax=ax, label=label)
            handles = []
            if signed:
                # The rest point A = 0 has v_net = 0 identically; it is not a closed path.
                moving = amplitudes != 0.0
                finite = values[moving][np.isfinite(values[moving])]
                if (np.count_nonzero(moving) > 1 and finite.size
                        and finite.min() < 0.0 < finite.max()):
                    contour = ax.contour(omegas, amplitudes[moving], values[moving], levels=[0.0],
                                         colors="k", linewidths=1.0)
                    ax.clabel(contour, fmt={0.0: "$v_{net}$ = 0"}, fontsize=8)
                    handles.append(Line2D([], [], color="k", lw=1.0, label=ZERO_CONTOUR_LABEL))
            if failed.any():
                rows, cols = np.nonzero(failed)
                handles += ax.plot(omegas[cols], amplitudes[rows], "kx", ms=4, label="not converged")
            if handles:
                ax.legend(handles=handles, loc="upper right", fontsize=8)
            ax.set(xlabel="forcing frequency $\\Omega$ (rad/s)", ylabel="forcing amplitude A (N m)",
                   title=label)
    elif amplitudes.size > 1 or omegas.size > 1:
        along_a = amplitudes.size > 1
        x = amplitudes if along_a else omegas
        u_line, v_line = (u0[:, 0], vnet[:, 0]) if along_a else (u0[0, :], vnet[0, :])
        fixed = (f"$\\Omega$ = {omegas[0]:g} rad/s" if along_a else f"A = {amplitudes[0]:g} N m")
        xlabel = "forcing amplitude A (N m)" if along_a else "forcing frequency $\\Omega$ (rad/s)"
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        axes[0].plot(x, u_line, lw=1.2)
        axes[0].set(xlabel=xlabel, ylabel="$u_0$ (m/s)", title=f"(a) $u_0$, {fixed}")
        axes[1].plot(x, v_line, lw=1.2, label="signed $v_{net}$")
        axes[1].plot(x, np.abs(v_line), lw=0.8, ls="--", label="$|v_{net}|$ (12)")
        axes[1].axhline(0.0, color="k", lw=0.6)
        axes[1].legend(fontsize=8)
        axes[1].set(xlabel=xlabel, ylabel="$v_{net}$ (m/s)", title=f"(b) $v_{{net}}$, {fixed}")
    else:
        return None
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_sweep(result: "SweepResult", png_path: str | Path, title: str = "") -> Path | None:
    """Fig. 9 (2-D grid: heat maps of u_0 and signed v_net with linear colour bars, the
    signed one symmetric about zero (:func:`signed_norm`), and the labelled v_net = 0
    contour) or Fig. 10 (one Omega: lines over A; one A: lines over Omega).
    Returns the PNG path, or None for a single point."""
    fig = sweep_figure(result, title)
    if fig is None:
        return None
    png_path = Path(png_path)
    fig.savefig(png_path, dpi=110, format="png")
    plt.close(fig)
    return png_path


def plot_paths(paths: Sequence[tuple[str, np.ndarray, np.ndarray]], png_path: Path, title: str) -> None:
    n = len(paths)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.4 * rows), squeeze=False)
    for ax, (label, x, y) in zip(axes.ravel(), paths):
        ax.plot(x, y, lw=1.0)
        ax.plot(x[:1], y[:1], "o", ms=4, color="C3", label="start")
        ax.set(xlabel="x (m)", ylabel="y (m)", title=label)
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=8, loc="best")
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110, format="png")
    plt.close(fig)


def plot_branch(branch, png_path: str | Path, *, with_u0: bool = False, title: str | None = None) -> Path:
    """A continued branch (:class:`harness.analysis.continuation.Branch`): v_net (12) and the
    signed v_net [m/s] (and u_0 [m/s] first if ``with_u0``: Fig. 10), and the largest Floquet
    multiplier |mu|, against the parameter; the located zeros, extrema, folds and period
    doublings marked."""
    p = np.array([q.parameter for q in branch.points])
    name = "A (N m)" if branch.parameter == "amplitude" else "$\\Omega$ (rad/s)"
    fixed = (f"$\\Omega$ = {branch.forcing_frequency:g} rad/s" if branch.parameter == "amplitude"
             else f"A = {branch.amplitude:g} N m")
    if with_u0:
        fig, (first, top, bottom) = plt.subplots(3, 1, figsize=(7.5, 8.6), sharex=True)
        first.plot(p, [q.u0 for q in branch.points], lw=1.4, color="C0")
        first.set(ylabel="$u_0$ (m/s)", title=title or "")
    else:
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 6.4), sharex=True)
    # the located zeros and extrema are points of the branch too: drawn in their place
    curve = sorted([(q.parameter, q.vnet, q.vnet_signed) for q in branch.points]
                   + [(z.parameter, z.vnet, 0.0) for z in branch.vnet_zeros]
                   + [(e.parameter, e.vnet, e.vnet_signed) for e in branch.vnet_extrema])
    if not any(q.tangent[2] * branch.points[0].tangent[2] <= 0.0 for q in branch.points):
        cp, cv, cs = (np.array(c) for c in zip(*curve))
    else:   # a branch with a fold: in arclength order, the branch points alone
        cp, cv, cs = p, [q.vnet for q in branch.points], [q.vnet_signed for q in branch.points]
    top.plot(cp, cv, lw=1.4, label="$v_{net}$ (12)")
    top.plot(cp, cs, lw=1.0, ls="--", label="signed $v_{net}$")
    top.axhline(0.0, color="0.6", lw=0.6)
    if branch.vnet_zeros:
        top.plot([z.parameter for z in branch.vnet_zeros], [0.0] * len(branch.vnet_zeros), "o",
                 color="C3", ms=5, label="closed paths ($v_{net}$ = 0)")
    if branch.vnet_extrema:
        top.plot([e.parameter for e in branch.vnet_extrema], [e.vnet for e in branch.vnet_extrema],
                 "^", color="C2", ms=6, label="extrema of $v_{net}$")
    top.set(ylabel="$v_{net}$ (m/s)",
            title="" if with_u0 else (title or f"Continuation of the limit cycle, {fixed}"))
    top.legend(fontsize=8, loc="best")
    bottom.semilogy(p, [q.max_multiplier for q in branch.points], lw=1.2, color="C4")
    for event, marker, label in ((branch.folds, "s", "fold"), (branch.period_doublings, "D", "period doubling")):
        for k, e in enumerate(event):
            bottom.axvline(e.parameter, color="C3", lw=0.8, ls=":", label=label if k == 0 else None)
    bottom.set(xlabel=name, ylabel="largest |multiplier|")
    if branch.folds or branch.period_doublings:
        bottom.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(Path(png_path), dpi=_DPI, format="png")
    plt.close(fig)
    return Path(png_path)
