"""Error against cost from bench_poisson's CSV: for each (dimension, coefficient) panel, the
max-norm error against setup + solve time of every solver over the grid sizes. Writes FILE.png
next to FILE.csv, and prints the time ratios the closing note quotes."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

path = sys.argv[1]
rows = list(csv.DictReader(open(path)))
panels = sorted({(int(r["dim"]), r["coef"]) for r in rows})
cols = 2 if len(panels) > 1 else 1
nrows = (len(panels) + cols - 1) // cols
fig, axes = plt.subplots(nrows, cols, figsize=(7.5 * cols, 5.2 * nrows), constrained_layout=True, squeeze=False)
style = {"mg": "o-", "mg-fmg": "o--", "mgpcg": "s-", "mgpcg-fmg": "s--", "eigen-iccg": "x-"}
for ax, (dim, coef) in zip(axes.flat, panels):
    series = defaultdict(list)
    for r in rows:
        if int(r["dim"]) == dim and r["coef"] == coef:
            series[r["solver"]].append((int(r["n"]), float(r["setup_s"]) + float(r["solve_s"]), float(r["maxerr"])))
    for solver, pts in sorted(series.items()):
        pts.sort()
        ax.loglog([p[1] for p in pts], [p[2] for p in pts], style.get(solver, "^:"), label=solver, ms=5)
        for n, t, e in pts:
            if solver in ("mg-fmg", "eigen-iccg"):
                ax.annotate(f"{n}", (t, e), fontsize=7, textcoords="offset points", xytext=(3, 3))
    ax.set_title(f"{dim}-D, b {coef}: max error vs setup + solve")
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("max |u - u_exact|")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
png = path[:-4] + ".png" if path.endswith(".csv") else path + ".png"
fig.savefig(png, dpi=110)
print(f"wrote {png}")

# Ratios: best slurry against each peer at equal problem.
best = defaultdict(dict)
for r in rows:
    key = (int(r["dim"]), int(r["n"]), r["coef"])
    best[key][r["solver"]] = float(r["setup_s"]) + float(r["solve_s"])
for key in sorted(best):
    s = best[key]
    ours = min((t for k, t in s.items() if k.startswith("mg")), default=None)
    if ours is None:
        continue
    peers = ", ".join(f"{k} {t / ours:.1f}x" for k, t in sorted(s.items()) if not k.startswith("mg"))
    print(f"{key[0]}-D n={key[1]} {key[2]}: slurry best {ours:.3g} s; peers slower by: {peers}")
