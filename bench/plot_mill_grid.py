#!/usr/bin/env python3
"""Chart of bench/mill_grid_study.sh: plot_mill_grid.py OUT_DIR (reads OUT_DIR/mill_grid.csv, writes
mill_grid.png; prints the observed order of the power from the three finest grids, the Richardson
estimate and Roache's grid convergence index of the finest grid, safety factor 1.25)."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = sys.argv[1]
    every = list(csv.DictReader(open(os.path.join(out, "mill_grid.csv"))))
    rows = [r for r in every if r["exit"] == "0" and r["power_W"]]
    failed = [r for r in every if not (r["exit"] == "0" and r["power_W"])]
    rows.sort(key=lambda r: -float(r["h_mm"]))
    h = [float(r["h_mm"]) for r in rows]
    P = [float(r["power_W"]) for r in rows]
    res = [100 * float(r["energy_balance_residual"]) for r in rows]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ax[0].plot(h, P, "o-", label="power, mean over 0.1-0.2 s")
    title = "closed mill, 2000 rpm, CFL 0.2"
    if len(rows) >= 3:
        (h1, P1), (h2, P2), (h3, P3) = list(zip(h, P))[-3:]
        r = h1 / h2
        d1, d2 = P2 - P1, P3 - P2
        if abs(h2 / h3 - r) > 1e-9 * r:
            print(f"refinement ratios differ ({h1 / h2:g}, {h2 / h3:g}): no observed order from these three")
        elif d2 == 0 or d1 / d2 <= 0:
            print(f"not monotone (differences {d1:+.1f} W, {d2:+.1f} W): no observed order")
        elif d1 / d2 <= 1:
            print(f"differences do not shrink ({d1:+.1f} W, {d2:+.1f} W): not converging on these grids")
        else:  # monotone and shrinking: an order exists
            p = math.log(d1 / d2) / math.log(r)
            P_inf = P3 + d2 / (r ** p - 1)
            gci = 1.25 * abs(d2 / P3) / (r ** p - 1)
            print(f"observed order {p:.3f}, Richardson estimate {P_inf:.1f} W, GCI of the finest grid {100 * gci:.2f} %")
            ax[0].axhline(P_inf, ls="--", c="gray", label=f"Richardson estimate {P_inf:.0f} W (order {p:.2f})")
    for k, r in enumerate(failed):  # a run that failed has no power: say so on the chart
        print(f"h = {r['h_mm']} mm: the run failed (exit {r['exit']})")
        ax[0].text(0.3, 0.3 - 0.07 * k, f"h = {r['h_mm']} mm: the run failed (exit {r['exit']})", transform=ax[0].transAxes, color="C3")
    ax[0].set_xlabel("h [mm]")
    ax[0].set_ylabel("shaft power [W]")
    ax[0].set_xscale("log")
    ax[0].legend()
    ax[0].set_title(title)
    ax[1].plot(h, res, "o-", label="energy")
    if all(r.get("angular_momentum_residual") for r in rows):
        ax[1].plot(h, [100 * float(r["angular_momentum_residual"]) for r in rows], "s-", label="angular momentum")
    if all(r.get("residual_beyond_scheme_losses") for r in rows):
        ax[1].plot(h, [100 * float(r["residual_beyond_scheme_losses"]) for r in rows], "^--", label="energy, beyond the schemes' losses")
    if all(r.get("residual_beyond_booked_losses") for r in rows):
        ax[1].plot(h, [100 * float(r["residual_beyond_booked_losses"]) for r in rows], "v:", label="energy, and the heat withheld")
    ax[1].axhline(1.0, ls=":", c="gray", label="the issue's 1 %")
    ax[1].set_xlabel("h [mm]")
    ax[1].set_ylabel("balance residual over 0.1-0.2 s [%]")
    ax[1].set_xscale("log")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "mill_grid.png"), dpi=110)


if __name__ == "__main__":
    main()
