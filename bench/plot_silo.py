#!/usr/bin/env python3
"""Beverloo fit of the silo bench: W = C (D - k d)^n per geometry (k by a scan, C and n by least
squares in log-log for each k), against Beverloo's n = 3/2 (2-D slot) and 5/2 (axisymmetric).
   plot_silo.py silo.csv silo_fit.csv silo.png"""
import csv
import sys

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

D_BEAD = 1e-3  # m, scenes/silo.toml
BEVERLOO = {"slot": 1.5, "axisymmetric": 2.5}


def fit(D, W):
    best = None
    for k in np.linspace(0.0, 0.9 * D.min() / D_BEAD, 901):
        x = np.log(D - k * D_BEAD)
        A = np.vstack([x, np.ones_like(x)]).T
        coef, res, *_ = np.linalg.lstsq(A, np.log(W), rcond=None)
        r = float(np.sum((A @ coef - np.log(W)) ** 2))
        if best is None or r < best[0]:
            best = (r, k, coef[0], np.exp(coef[1]))
    # n with k = 0 too (no free length), for comparison
    A = np.vstack([np.log(D), np.ones_like(D)]).T
    n0 = np.linalg.lstsq(A, np.log(W), rcond=None)[0][0]
    return best, n0


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    out = open(sys.argv[2], "w")
    out.write("geometry,n,k,C,n_with_k0,beverloo_n,rms_log_residual,points\n")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    for geo, colour in (("slot", "C0"), ("axisymmetric", "C1")):
        pts = [(float(r["D_m"]), float(r["W"])) for r in rows if r["geometry"] == geo and float(r["W"]) > 0]
        if len(pts) < 3:
            continue
        D, W = map(np.array, zip(*sorted(pts)))
        (res, k, n, C), n0 = fit(D, W)
        rms = np.sqrt(res / len(D))
        out.write(f"{geo},{n:.4f},{k:.3f},{C:.6g},{n0:.4f},{BEVERLOO[geo]},{rms:.3g},{len(D)}\n")
        print(f"silo fit {geo}: n = {n:.3f} (Beverloo {BEVERLOO[geo]}), k = {k:.2f}, C = {C:.4g}; with k = 0: n = {n0:.3f}")
        unit = [r["W_unit"] for r in rows if r["geometry"] == geo][0]
        dd = np.linspace(D.min() * 0.9, D.max() * 1.05, 100)
        ax[0].loglog(D * 1e3, W, "o", color=colour, label=f"{geo} ({unit})")
        ax[0].loglog(dd * 1e3, C * (dd - k * D_BEAD) ** n, "-", color=colour, lw=1,
                   label=f"fit n = {n:.2f}, k = {k:.1f}")
        x = D - k * D_BEAD
        ax[1].loglog(x * 1e3, W / W[0], "o", color=colour, label=geo)
        ax[1].loglog(x * 1e3, (x / x[0]) ** BEVERLOO[geo], ":", color=colour, label=f"Beverloo n = {BEVERLOO[geo]}")
    ax[0].set_xlabel("orifice width D [mm]")
    ax[0].set_ylabel("discharge rate W")
    ax[0].legend(fontsize=8)
    ax[0].set_title("silo discharge (slurry, granular scene)")
    ax[1].set_xlabel("D - k d [mm]")
    ax[1].set_ylabel("W / W(smallest D)")
    ax[1].legend(fontsize=8)
    ax[1].set_title("against Beverloo's exponent")
    fig.tight_layout()
    fig.savefig(sys.argv[3], dpi=110)


if __name__ == "__main__":
    main()
