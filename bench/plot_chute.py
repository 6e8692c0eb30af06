"""Draws the chute paper's figures from one run folder of scenes/chute.toml (PNG, into the folder
or a second argument): the phi_s iso-contours at the snapshot times (Fig. 2), the streamwise-
averaged u_s(x3) (Figs. 3/10), the fluid's vorticity (Fig. 4), Delta p = p_s - p_f and
Delta u = u_s1 - u_f1 (Figs. 5-6), the configuration stresses (Fig. 7), the time series of
diagnostics.csv, and the interface's dominant wavelength against Coleman & Eling (Fig. 9).
Lengths in h, times in t_ref, velocities in u_ref, pressures in p_ref = 1e5 Pa, as in the paper.
Usage: plot_chute.py RUN_DIR [PNG_DIR]"""
import csv
import glob
import math
import os
import sys
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

run = sys.argv[1]
out = sys.argv[2] if len(sys.argv) > 2 else run
os.makedirs(out, exist_ok=True)
with open(os.path.join(run, "scene.toml"), "rb") as f:
    scene = tomllib.load(f)
chute = scene.get("chute", {})
h = chute.get("bed_height", 0.115)
g = chute.get("g", 9.81)
d_p = chute.get("d_p", 1e-3)
t_ref, u_ref, p_ref = math.sqrt(h / g), math.sqrt(g * h), 1e5

snaps = []
for path in sorted(glob.glob(os.path.join(run, "snapshot_*.h5"))):
    with h5py.File(path, "r") as f:
        fields = {k: f["fields"][k][...] for k in f["fields"].keys()}
        snaps.append({"t": f.attrs["time"] / t_ref, "x": f["grid/x"][...] / h, "y": f["grid/y"][...] / h, **fields})
if not snaps:
    sys.exit(f"no snapshots in {run}")
# The paper's times when the run has them, else all snapshots after the first.
later = [s for s in snaps if s["t"] > 0]
panels = later[-6:] if len(later) > 6 else later


def grid_of(snaps_, ncols=2):
    n = len(snaps_)
    rows = max(1, math.ceil(n / ncols))
    fig, axes = plt.subplots(rows, ncols, figsize=(6.2 * ncols, 1.8 * rows + 0.6), squeeze=False, constrained_layout=True)
    return fig, axes.ravel()


def field_maps(name, key, label, scale=1.0, cmap="viridis", symmetric=False, contours=None):
    fig, axes = grid_of(panels)
    vals = [s[key] / scale for s in panels if key in s]
    if not vals:
        plt.close(fig)
        return
    lim = max(float(np.nanmax(np.abs(v))) for v in vals)
    for ax, s in zip(axes, panels):
        q = s[key] / scale
        X, Y = np.meshgrid(s["x"], s["y"])
        if contours is not None:
            cs = ax.contour(X, Y, q, levels=contours, cmap=cmap, linewidths=0.8)
        else:
            kw = dict(vmin=-lim, vmax=lim) if symmetric else {}
            cs = ax.pcolormesh(X, Y, q, shading="auto", cmap=cmap, **kw)
        ax.set_title(f"t = {s['t']:.1f}")
        ax.set_aspect("equal")
        ax.set_xlabel("x1 / h")
        ax.set_ylabel("x3 / h")
    for ax in axes[len(panels):]:
        ax.axis("off")
    fig.colorbar(cs, ax=axes[: len(panels)].tolist(), shrink=0.8, label=label)
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)


field_maps("chute_fig2_phi.png", "s_phi", "phi_s", contours=np.linspace(0.05, 0.65, 7))
field_maps("chute_fig4_vorticity.png", "f_vorticity", "fluid vorticity [1/t_ref]", scale=1 / t_ref, cmap="RdBu_r", symmetric=True)
if "s_p" in panels[0] and "f_p" in panels[0]:
    for s in panels:
        s["dp"] = np.where(s["s_phi"] >= 0.35, s["s_p"] - s["f_p"], np.nan)
    field_maps("chute_fig5_dp.png", "dp", "p_s - p_f [p_ref] (where phi_s >= 0.35)", scale=p_ref, cmap="magma")
if "du_x" in panels[0]:
    for s in panels:
        s["du"] = np.where(s["s_phi"] >= 0.35, s["du_x"], np.nan)
    field_maps("chute_fig6_du.png", "du", "u_s1 - u_f1 [u_ref] (where phi_s >= 0.35)", scale=u_ref, cmap="RdBu_r", symmetric=True)

# Fig. 7: the configuration stresses Gamma phi_i phi_j, streamwise averaged, at the last panel's time.
last = panels[-1]
if "s_cxx" in last:
    fig, ax = plt.subplots(figsize=(5.5, 4.2), constrained_layout=True)
    for key, lab in (("s_cxx", "Gamma phi_1^2"), ("s_cxy", "Gamma phi_1 phi_3"), ("s_cyy", "Gamma phi_3^2")):
        ax.plot(np.mean(last[key], axis=1) / p_ref, last["y"], label=lab)
    ax.set_xlabel("configuration stress, streamwise mean [p_ref]")
    ax.set_ylabel("x3 / h")
    ax.set_title(f"t = {last['t']:.1f}")
    ax.legend()
    fig.savefig(os.path.join(out, "chute_fig7_configuration.png"), dpi=110)
    plt.close(fig)

# Figs. 3/10: the streamwise-averaged u_s(x3) at the profile times.
prof_path = os.path.join(run, "profiles.csv")
if os.path.exists(prof_path):
    rows = list(csv.DictReader(open(prof_path)))
    times = sorted({float(r["t"]) for r in rows})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    for t in times:
        sel = [r for r in rows if float(r["t"]) == t and r.get("at", "time") in ("time", "end")]
        z = [float(r["x3"]) for r in sel]
        # u_s in the bed (mean phi_s >= 0.35, the paper's Fig. 3), and wherever the mean holds
        # grains (>= 0.01: the entrained layer above too; beyond, u_s is the floored phase's).
        for ax, lo in ((axes[0], 0.35), (axes[1], 0.01)):
            keep = [r for r in sel if float(r["phi_s"]) >= lo]
            ax.plot([float(r["u_s"]) for r in keep], [float(r["x3"]) for r in keep], label=f"t = {t:.1f}")
        axes[2].plot([float(r["phi_s"]) for r in sel], z, label=f"t = {t:.1f}")
    axes[0].set_xlabel("streamwise mean u_s1 [u_ref], in the bed (mean phi_s >= 0.35)")
    axes[1].set_xlabel("streamwise mean u_s1 [u_ref] (mean phi_s >= 0.01)")
    axes[2].set_xlabel("streamwise mean phi_s")
    for ax in axes:
        ax.set_ylabel("x3 / h")
        ax.legend(fontsize=8)
    axes[1].set_ylim(0, 2.0)
    axes[2].set_ylim(0, 2.0)
    fig.savefig(os.path.join(out, "chute_fig3_profiles.png"), dpi=110)
    plt.close(fig)

# The time series, with Fig. 9's comparison: Coleman & Eling, lambda / d_p = 175 d_p^0.75 (d_p in mm).
diag_path = os.path.join(run, "diagnostics.csv")
if os.path.exists(diag_path):
    d = list(csv.DictReader(open(diag_path)))
    col = {k: np.array([float(r[k]) for r in d]) for k in d[0].keys()}
    t = col["t"]
    fig, axes = plt.subplots(2, 3, figsize=(14, 7), constrained_layout=True)
    ce = 175.0 * (d_p * 1e3) ** 0.75 * d_p / h
    axes[0, 0].plot(t, col["wavelength"], ".", ms=2, label="slurry: dominant mode of x3(x1)")
    axes[0, 0].axhline(ce, color="k", ls="--", label=f"Coleman & Eling: {ce:.2f} h")
    axes[0, 0].axhline(20 / 4, color="gray", ls=":", label="l / 4 (the paper's long waves)")
    axes[0, 0].set_ylabel("wavelength / h")
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].plot(t, col["amplitude"])
    axes[0, 1].set_ylabel("amplitude of that mode / h")
    axes[0, 2].semilogy(t, np.maximum(col["max_abs_dp"], 1e-12), label="max |p_s - p_f| [p_ref]")
    axes[0, 2].semilogy(t, np.maximum(col["max_abs_du"], 1e-12), label="max |u_s - u_f| [u_ref]")
    axes[0, 2].legend(fontsize=8)
    axes[0, 2].set_title("in the bed (phi_s >= 0.35)")
    axes[1, 0].plot(t, col["u_s_max"], label="grains (phi_s >= 0.35)")
    axes[1, 0].plot(t, col["u_f_max"], label="fluid")
    axes[1, 0].set_ylabel("max speed [u_ref]")
    axes[1, 0].legend(fontsize=8)
    axes[1, 1].plot(t, col["shields"])
    axes[1, 1].set_ylabel("Shields number")
    m_s, m_f = col["mass_s"], col["mass_f"]
    axes[1, 2].plot(t, m_s / m_s[0] - 1, label="grains")
    axes[1, 2].plot(t, m_f / m_f[0] - 1, label="fluid")
    axes[1, 2].set_ylabel("relative mass change")
    axes[1, 2].legend(fontsize=8)
    for ax in axes.ravel():
        ax.set_xlabel("t / t_ref")
    fig.savefig(os.path.join(out, "chute_timeseries.png"), dpi=110)
    plt.close(fig)
print(f"plot_chute: figures in {out}")
