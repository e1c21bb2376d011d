"""The Fig. 9 grid (A = 0:40:41 x Omega = 0.5:20:40) shot point by point through one plant:
every point's measures and counts as CSV lines, for comparing two versions of the shooting.

    python -m tests.helpers.fig9_shooting OUT.csv           # write
    python -m tests.helpers.fig9_shooting OUT.csv REF.csv   # write, then compare with REF

``data/fig9_shooting_main.csv`` was written by main at e6b8a5c (before issue 13's cheaper
shooting: central-difference Jacobians in every Newton iteration, 32.7 periods per point).
"""
from __future__ import annotations

import sys
import time

import numpy as np

from harness.analysis.limit_cycle import find_limit_cycle
from harness.fmu.plant import open_plant

COLUMNS = ("A", "Omega", "converged", "u0", "vnet", "vnet_signed", "C_u", "C_w",
           "max_multiplier", "periods", "newton_iterations")


def fig9_grid(n_a: int = 41, n_omega: int = 40) -> list[tuple[float, float]]:
    return [(float(a), float(w)) for a in np.linspace(0.0, 40.0, n_a)
            for w in np.linspace(0.5, 20.0, n_omega)]


def shoot(points, fmu_path=None) -> list[dict]:
    rows = []
    with open_plant(fmu_path) as plant:
        for a, w in points:
            c = find_limit_cycle(a, w, plant=plant, with_hb_error=False)
            rows.append({"A": a, "Omega": w, "converged": int(c.converged), "u0": c.u0,
                         "vnet": c.vnet, "vnet_signed": c.vnet_signed, "C_u": c.C_u,
                         "C_w": c.C_w, "max_multiplier": c.max_multiplier,
                         "periods": c.periods, "newton_iterations": c.newton_iterations})
    return rows


def write(rows, path) -> None:
    with open(path, "w") as out:
        out.write(",".join(COLUMNS) + "\n")
        for r in rows:
            out.write(",".join(repr(r[k]) for k in COLUMNS) + "\n")


def read(path) -> list[dict]:
    with open(path) as stream:
        names = stream.readline().strip().split(",")
        return [dict(zip(names, (float(v) for v in line.strip().split(",")))) for line in stream]


def max_differences(rows, reference) -> dict:
    assert len(rows) == len(reference)
    out = {}
    for key in ("u0", "vnet", "vnet_signed", "C_u", "C_w", "max_multiplier"):
        out[key] = max(abs(float(r[key]) - float(s[key])) for r, s in zip(rows, reference))
    out["converged_mismatch"] = sum(int(r["converged"]) != int(s["converged"])
                                    for r, s in zip(rows, reference))
    out["periods_mean"] = sum(float(r["periods"]) for r in rows) / len(rows)
    out["reference_periods_mean"] = sum(float(s["periods"]) for s in reference) / len(reference)
    return out


if __name__ == "__main__":
    start = time.perf_counter()
    grid_rows = shoot(fig9_grid())
    wall = time.perf_counter() - start
    write(grid_rows, sys.argv[1])
    print(f"{len(grid_rows)} points, {wall:.2f} s, {wall / len(grid_rows) * 1e3:.3f} ms/point, "
          f"mean periods {sum(r['periods'] for r in grid_rows) / len(grid_rows):.2f}")
    if len(sys.argv) > 2:
        print(max_differences(read(sys.argv[1]), read(sys.argv[2])))
