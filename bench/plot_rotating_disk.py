#!/usr/bin/python3
"""Enclosed rotating disk: the moment coefficient C_M against Re = Omega a^2 / nu on each grid,
with Daily & Nece's laminar regime I, 2 pi / (G Re), and beside it C_M over regime I against the
run's wall time (the grid's cost), from rotating_disk_runs.csv. Writes OUT.png.
   plot_rotating_disk.py OUT.png rotating_disk_runs.csv"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out, runs_csv):
    rows = list(csv.DictReader(open(runs_csv)))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
    res = sorted({float(r["Re"]) for r in rows})
    ax.loglog(res, [next(float(r["C_M_regime_I"]) for r in rows if float(r["Re"]) == re) for re in res], "k-",
              label="Daily & Nece regime I, 2π/(G Re)")
    for grid, mark in zip(sorted({r["grid"] for r in rows}, key=lambda g: int(g.split("x")[0])), "os^"):
        sel = [r for r in rows if r["grid"] == grid]
        ax.loglog([float(r["Re"]) for r in sel], [float(r["C_M"]) for r in sel], mark, mfc="none", label=f"slurry {grid}")
        bx.semilogx([float(r["wall_s"]) for r in sel], [float(r["ratio"]) for r in sel], mark + "-", label=f"slurry {grid}")
        for r in sel:
            bx.annotate(f"Re {float(r['Re']):g}", (float(r["wall_s"]), float(r["ratio"])), textcoords="offset points",
                        xytext=(4, 4), fontsize=8)
    ax.set_xlabel("Re = Ω a² / ν")
    ax.set_ylabel("C_M = 2 T / (ρ Ω² a⁵)")
    ax.set_title("enclosed rotating disk, G = s/a = 0.05")
    ax.legend()
    bx.set_xlabel(f"wall time [s] ({rows[0]['machine']})")
    bx.set_ylabel("C_M / regime I (rim and edges included)")
    bx.set_title("against cost")
    bx.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
