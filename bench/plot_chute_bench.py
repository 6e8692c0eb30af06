"""Charts of bench/run_chute.sh (chute_bench.png) and bench/run_chute_studies.sh
(chute_studies.png), whichever CSVs the folder holds. Usage: plot_chute_bench.py OUT_DIR"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]


def rows(name):
    path = os.path.join(out, name)
    return list(csv.DictReader(open(path))) if os.path.exists(path) else []


cost, grid = rows("chute_cost.csv"), rows("chute_grid.csv")
if cost or grid:
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    for mode, mk in (("adaptive", "o-"), ("paper", "s--")):
        sel = [r for r in cost if r["dt_mode"] == mode]
        cells = [float(r["cells"]) for r in sel]
        axes[0].loglog(cells, [float(r["us_per_cell_step"]) for r in sel], mk, label=f"{mode} dt")
        axes[1].loglog(cells, [float(r["steps_per_t_ref"]) for r in sel], mk, label=f"{mode} dt (first t_ref)")
    axes[0].set_xlabel("cells")
    axes[0].set_ylabel("wall time per cell-step [us]")
    axes[1].set_xlabel("cells")
    axes[1].set_ylabel("steps per t_ref")
    for ax in axes[:2]:
        ax.legend()
    if len(grid) >= 2:
        fine = grid[-1]
        wall = [float(r["wall_s"]) for r in grid[:-1]]
        for key, mk, lab in (("interface_mean_over_h", "o-", "interface mean height"), ("amplitude_over_h", "s--", "wave amplitude")):
            err = [abs(float(r[key]) - float(fine[key])) for r in grid[:-1]]
            axes[2].loglog(wall, err, mk, label=f"|{lab} - {fine['grid']}'s| / h at t = 5 t_ref")
            for r, w, e in zip(grid[:-1], wall, err):
                axes[2].annotate(r["grid"], (w, e), fontsize=8)
        axes[2].set_xlabel("wall time [s]")
        axes[2].set_ylabel("difference from the finest grid")
        axes[2].legend(fontsize=8)
    fig.savefig(os.path.join(out, "chute_bench.png"), dpi=110)
    plt.close(fig)

studies = rows("chute_studies.csv")
if studies:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    ang = [r for r in studies if r["study"] == "angle"]
    k2 = [r for r in studies if r["study"] == "k2"]
    for ax, sel, key, lab, log in ((axes[0], ang, "value", "angle a [deg]", False), (axes[1], k2, "value", "k2 [m^4/s^2]", True)):
        x = [float(r[key]) for r in sel]
        ax.plot(x, [float(r["t_peak_t_ref"]) for r in sel], "o-", label="time of the largest interface amplitude [t_ref]")
        ax.plot(x, [10 * float(r["peak_amplitude_over_h"]) for r in sel], "s-", label="10 x that amplitude / h")
        if log:
            ax.set_xscale("log")
        ax.set_xlabel(lab)
        ax.legend(fontsize=8)
    fig.savefig(os.path.join(out, "chute_studies.png"), dpi=110)
    plt.close(fig)
# Fig. 10: u_s profiles at t = 43 t_ref for each angle; Fig. 11: phi_s at t = 43 for each k2
# (the study runs' profiles.csv and the snapshot nearest t = 43).
if studies:
    import glob
    import h5py
    import numpy as np

    t_ref = math.sqrt(0.115 / 9.81)
    ang = [r for r in studies if r["study"] == "angle"]
    if ang and any(os.path.exists(os.path.join(out, f"chute_angle_{r['value']}", "profiles.csv")) for r in ang):
        fig, ax = plt.subplots(figsize=(5.5, 4.4), constrained_layout=True)
        for r in ang:
            path = os.path.join(out, f"chute_angle_{r['value']}", "profiles.csv")
            if not os.path.exists(path):
                continue
            rows_ = [q for q in csv.DictReader(open(path)) if q.get("at", "time") == "time"]
            times = sorted({float(q["t"]) for q in rows_})
            if not times:
                continue
            t43 = min(times, key=lambda t: abs(t - 43.0))
            sel = [q for q in rows_ if float(q["t"]) == t43 and float(q["phi_s"]) >= 0.01]
            ax.plot([float(q["u_s"]) for q in sel], [float(q["x3"]) for q in sel], label=f"a = {r['value']} deg (t = {t43:.1f})")
        ax.set_xlabel("streamwise mean u_s1 [u_ref] (where the mean phi_s >= 0.01)")
        ax.set_ylabel("x3 / h")
        ax.legend(fontsize=8)
        fig.savefig(os.path.join(out, "chute_fig10_angles.png"), dpi=110)
        plt.close(fig)
    k2 = [r for r in studies if r["study"] == "k2"]
    if k2 and any(glob.glob(os.path.join(out, f"chute_k2_{r['value']}", "snapshot_*.h5")) for r in k2):
        fig, axes = plt.subplots(len(k2), 1, figsize=(8, 1.9 * len(k2) + 0.5), squeeze=False, constrained_layout=True)
        for ax, r in zip(axes.ravel(), k2):
            files = sorted(glob.glob(os.path.join(out, f"chute_k2_{r['value']}", "snapshot_*.h5")))
            best = None
            for fpath in files:
                with h5py.File(fpath, "r") as f:
                    t = f.attrs["time"] / t_ref
                    if best is None or abs(t - 43) < abs(best[0] - 43):
                        best = (t, fpath)
            if best is None:
                ax.axis("off")
                continue
            with h5py.File(best[1], "r") as f:
                phi = f["fields/s_phi"][...]
                x, y = f["grid/x"][...] / 0.115, f["grid/y"][...] / 0.115
            X, Y = np.meshgrid(x, y)
            ax.contour(X, Y, phi, levels=np.linspace(0.05, 0.65, 7), cmap="viridis", linewidths=0.8)
            ax.set_aspect("equal")
            ax.set_title(f"k2 = {r['value']} m^4/s^2, t = {best[0]:.1f}", fontsize=9)
            ax.set_ylabel("x3 / h")
        axes.ravel()[-1].set_xlabel("x1 / h")
        fig.savefig(os.path.join(out, "chute_fig11_k2.png"), dpi=110)
        plt.close(fig)
print(f"plot_chute_bench: charts in {out}")
