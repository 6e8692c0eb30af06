#!/usr/bin/python3
"""Surge front of the dam break against Martin & Moyce (1952): Z = x/a against T = t sqrt(2g/a)
for each front.csv given (label=path), with both measured column sizes; beside it the residual
column at the back wall, H/a against T, from the height.csv next to each front.csv (the data
file holds the fronts only, so the heights are compared between grids). Writes OUT.png.
   plot_dam_break.py OUT.png 80x30=results/dam80/front.csv 160x60=results/dam160/front.csv"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out, runs):
    here = os.path.dirname(os.path.abspath(__file__))
    data = list(csv.DictReader(open(os.path.join(here, "data", "martin_moyce1952.csv"))))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
    for a, mark in (("1.125", "o"), ("2.25", "s")):
        pts = [(float(r["T"]), float(r["Z"])) for r in data if r["a_in"] == a]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], mark, mfc="none", color="k",
                label=f"Martin & Moyce, a = {a} in")
    for spec in runs:
        label, path = spec.split("=", 1)
        rows = list(csv.DictReader(open(path)))
        ax.plot([float(r["T"]) for r in rows], [float(r["Z"]) for r in rows], "-", label=f"slurry {label}")
        hpath = os.path.join(os.path.dirname(path), "height.csv")
        if os.path.exists(hpath):
            h = list(csv.DictReader(open(hpath)))
            bx.plot([float(r["T"]) for r in h], [float(r["H_over_a"]) for r in h], "-", label=f"slurry {label}")
    ax.set_xlabel("T = t (2g/a)^1/2")
    ax.set_ylabel("Z = front / a")
    ax.set_title("Dam break, n² = 2: surge front", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    bx.set_xlabel("T = t (2g/a)^1/2")
    bx.set_ylabel("H / a, residual column at the back wall")
    bx.set_title("Dam break, n² = 2: column height", fontsize=10)
    bx.grid(True, alpha=0.3)
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
