#!/usr/bin/python3
"""Spin-up to a paraboloid: left, each grid's free surface (column heights, the liquid volume over
each annulus) against the exact paraboloid z0 + Omega^2 r^2 / (2 g); middle, the column heights'
error across the radius; right, the surface's error (max and disk-mean) against the run's wall
time, from spin_up_runs.csv. Writes OUT.png.
   plot_spin_up.py OUT.png runs.csv 16x40=results/spin16/paraboloid.csv ..."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out, runs_csv, surfaces):
    fig, (ax, cx, bx) = plt.subplots(1, 3, figsize=(16, 4.5))
    exact_drawn = False
    for spec in surfaces:
        label, path = spec.split("=", 1)
        rows = list(csv.DictReader(open(path)))
        r = [1e3 * float(q["r"]) for q in rows]
        if not exact_drawn:
            ax.plot(r, [1e3 * float(q["h_paraboloid"]) for q in rows], "k-", lw=2.5, alpha=0.35,
                    label="paraboloid (annulus means)")
            exact_drawn = True
        ax.plot(r, [1e3 * float(q["h_column"]) for q in rows], ".-", ms=4, label=f"slurry {label}")
        cx.plot(r, [1e6 * (float(q["h_column"]) - float(q["h_paraboloid"])) for q in rows], ".-", ms=4, label=f"slurry {label}")
    ax.set_xlabel("r [mm]")
    ax.set_ylabel("surface height above the bottom [mm]")
    ax.set_title("free surface at t = 3 s, Omega = 20 rad/s")
    ax.legend()
    cx.axhline(0.0, color="k", lw=0.8)
    cx.set_xlabel("r [mm]")
    cx.set_ylabel("column height - paraboloid [um]")
    cx.set_title("surface error across the radius")
    cx.legend()
    runs = list(csv.DictReader(open(runs_csv)))
    wall = [float(q["wall_s"]) for q in runs]
    rise = float(runs[0]["rise_m"])
    bx.loglog(wall, [float(q["error_max_m"]) / rise for q in runs], "o-", label="max over columns")
    bx.loglog(wall, [float(q["error_l1_m"]) / rise for q in runs], "s-", label="disk mean")
    for q, w in zip(runs, wall):
        bx.annotate(q["grid"], (w, float(q["error_max_m"]) / rise), textcoords="offset points", xytext=(4, 4))
    bx.set_xlabel(f"wall time [s] ({runs[0]['machine']})")
    bx.set_ylabel("surface error / rise Omega^2 R^2 / (2 g)")
    bx.set_title("error against cost")
    bx.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
