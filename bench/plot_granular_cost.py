#!/usr/bin/env python3
"""Cost per cell-step of the granular step against grid size, split by its solves.
   plot_granular_cost.py granular_cost.csv granular_cost.png"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
n = [int(r["n"]) for r in rows]
cells = [int(r["cells"]) for r in rows]
fig, ax = plt.subplots(figsize=(6, 4))
for key, label in (("ms_per_step", "whole step"), ("pressure_ms_per_step", "pressure correction"),
                   ("predictor_ms_per_step", "momentum predictor"), ("temperature_ms_per_step", "temperature")):
    ax.plot(n, [float(r[key]) * 1e6 / c for r, c in zip(rows, cells)], "o-", label=label)
ax.set_xscale("log", base=2)
ax.set_xlabel("cells per side (collapsing block, n x n)")
ax.set_ylabel("ns per cell and step")
ax.set_title(f"granular step cost ({rows[0]['threads']} threads)")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
