#!/usr/bin/python3
"""Chart of bench_cavity's CSV: error against Ghia et al. (largest deviation on either centreline)
against wall time to the steady state, one line per code and scheme through the grids, the grid
size at each point; icoFoam rows extrapolated in time (no error) are drawn as vertical marks."""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path):
    rows = list(csv.DictReader(open(path)))
    series = {}
    for r in rows:
        series.setdefault((r["code"], r["scheme"]), []).append(r)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for (code, scheme), rs in sorted(series.items()):
        pts = [(float(r["wall_s"]), float(r["error"]), int(r["n"])) for r in rs if not math.isnan(float(r["error"]))]
        pts.sort(key=lambda p: p[2])
        style = dict(marker="s", ls="--", lw=2, color="k") if code == "icofoam" else dict(marker="o", ls="-")
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], label=f"{code} {scheme}", **style)
            for w, e, n in pts:
                ax.annotate(f"{n}²", (w, e), textcoords="offset points", xytext=(4, 4), fontsize=7)
        for r in rs:
            if math.isnan(float(r["error"])):
                ax.axvline(float(r["wall_s"]), color="k", ls=":", lw=1)
                ax.annotate(f"icoFoam {r['n']}² (time extrapolated)", (float(r["wall_s"]), 0.02), rotation=90,
                            fontsize=7, ha="right")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time to steady state [s]")
    ax.set_ylabel("max |error| vs Ghia et al. (1982) [m/s]")
    re = rows[0]["re"] if rows else "?"
    ax.set_title(f"Lid-driven cavity Re {re}: error against cost ({rows[0]['cpu'] if rows else ''})", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = path[:-4] + ".png" if path.endswith(".csv") else path + ".png"
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1])
