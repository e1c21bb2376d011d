"""Make docs/path-following.png: the scenarios circle and figure-eight (issue 19), each the
reference path with the actual and the period-mean centre-of-mass paths.

    .venv/bin/python docs/make_path_following.py     (about 15 s)
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PICTURE = ROOT / "docs" / "path-following.png"


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from harness.fileio import atomic_path
    from harness.scenarios.run import run_scenario
    from harness.scenarios.spec import load_scenario

    fig, axes = plt.subplots(1, 2, figsize=(10, 5.2))
    for axis, name in zip(axes, ("circle", "figure-eight")):
        result = run_scenario(load_scenario(ROOT / "scenarios" / f"{name}.toml"))
        s, m = result.signals, result.metrics
        px, py = result.scenario.reference_path.path.samples()
        axis.plot(px, py, "--", color="k", lw=1.0, label="reference path")
        axis.plot(s["x"], s["y"], color="0.6", lw=0.6, label="centre of mass")
        axis.plot(s["x_mean"], s["y_mean"], lw=1.4, label="period mean")
        time = result.run.time
        steady = s["cross_track"][time >= time[-1] - 60.0]
        axis.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
                 title=f"{name}: {result.scenario.duration:g} s, cross-track RMS of the last 60 s "
                       f"{math.sqrt(np.mean(steady ** 2)):.3g} m")
        axis.title.set_fontsize(9)
        axis.legend(fontsize=8, loc="upper left")
        print(name, {k: m[k] for k in ("cross_track_rms", "cross_track_max", "energy")})
    fig.tight_layout()
    with atomic_path(PICTURE) as temporary:
        fig.savefig(temporary, dpi=90, format="png")
    plt.close(fig)


if __name__ == "__main__":
    main()
