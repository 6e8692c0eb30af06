#!/usr/bin/env python3
"""Pictures of a mill run (scenes/mill.toml, docs/mill.md).

Usage: plot_mill.py RUN_DIR [SNAPSHOT]
Writes into RUN_DIR:
  mill_fields.png      the r-z plane at the last snapshot (or SNAPSHOT): bead volume fraction,
                       the beads' swirl over the disks' rim speed, the suspension (alpha) with the
                       fluid's in-plane velocity, the granular dissipation rate 3/2 rho eps T and
                       the beads' shear stress (log scales); the rotor in grey
  mill_timeseries.png  shaft power and torque of each phase, the energies, the dissipation rates
"""
import csv
import glob
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def scene_value(scene, key, default):
    """A number of the [mill] table of the resolved scene text (enough for the few keys used)."""
    in_mill = False
    for line in scene.splitlines():
        line = line.strip()
        if line.startswith("["):
            in_mill = line == "[mill]"
        elif in_mill and line.startswith(key + " ="):
            return float(line.split("=", 1)[1])
    return default


def fields_figure(run, snap):
    with h5py.File(snap, "r") as f:
        r = f["grid/x"][...]
        z = f["grid/y"][...]
        F = {k: f["fields"][k][...] for k in f["fields"].keys()}
        t = float(f.attrs["time"])
        scene = f.attrs["scene"].decode() if isinstance(f.attrs["scene"], bytes) else str(f.attrs["scene"])
    rpm = scene_value(scene, "rpm", 0.0)
    r_disk = scene_value(scene, "disk_radius", 0.04)
    omega = rpm * 2 * math.pi / 60
    rotor = np.zeros_like(F["b_rho"], dtype=bool)
    # The rotor: where neither phase is allowed (phi = 0 and the fluid mask is carried by alpha = 0
    # and zero velocity); recomputed from the geometry keys.
    shaft = scene_value(scene, "shaft_radius", 0.012)
    thick = scene_value(scene, "disk_thickness", 0.008)
    heights = []
    for line in scene.splitlines():
        if line.strip().startswith("disk_heights"):
            heights = [float(x) for x in line.split("=", 1)[1].strip(" []\n").split(",") if x.strip()]
    R, Z = np.meshgrid(r, z)
    rotor |= R < shaft
    for zd in heights:
        rotor |= (R < r_disk) & (np.abs(Z - zd) < 0.5 * thick)
    grey = np.ma.masked_where(~rotor, np.ones_like(R))

    def panel(ax, q, title, cmap, log=False, vmin=None, vmax=None):
        q = np.ma.masked_where(rotor, q)
        if log:
            q = np.ma.log10(np.ma.masked_less_equal(q, 0))
        im = ax.pcolormesh(r * 1e3, z * 1e3, q, cmap=cmap, shading="nearest", vmin=vmin, vmax=vmax)
        ax.pcolormesh(r * 1e3, z * 1e3, grey, cmap="Greys", vmin=0, vmax=2, shading="nearest")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("r [mm]")
        ax.set_aspect("equal")
        plt.colorbar(im, ax=ax, shrink=0.8)

    fig, axes = plt.subplots(1, 5, figsize=(15, 6.5))
    panel(axes[0], F["b_phi"], "bead fraction $\\phi_b$", "viridis", vmin=0, vmax=0.64)
    panel(axes[1], F["b_w"] / max(omega * r_disk, 1e-12), "beads' swirl / $\\Omega r_{disk}$", "magma", vmin=0, vmax=1)
    panel(axes[2], F["f_alpha"], "suspension $\\alpha$, fluid (u, v)", "Blues", vmin=0, vmax=1)
    step = max(1, len(r) // 12)
    axes[2].quiver(R[::step, ::step] * 1e3, Z[::step, ::step] * 1e3, F["f_u"][::step, ::step], F["f_v"][::step, ::step], scale=None, width=0.006)
    panel(axes[3], F["m_gran_power"], "log10 granular dissipation [W/m$^3$]", "inferno", log=True)
    panel(axes[4], F["m_tau_b"], "log10 beads' shear stress [Pa]", "cividis", log=True)
    axes[0].set_ylabel("z [mm]")
    fig.suptitle(f"mill at {rpm:.0f} rpm, t = {t:.3g} s ({os.path.basename(run.rstrip('/'))})")
    fig.tight_layout()
    out = os.path.join(run, "mill_fields.png")
    fig.savefig(out, dpi=110)
    print("wrote", out)


def series_figure(run):
    rows = list(csv.DictReader(open(os.path.join(run, "mill.csv"))))
    if not rows:
        return
    col = lambda k: np.array([float(x[k]) for x in rows])  # noqa: E731
    t = col("t")
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    ax[0].plot(t, col("power"), label="shaft power [W]")
    ax[0].plot(t, -col("torque_beads") * col("omega"), "--", label="of it: the beads'")
    ax[0].plot(t, -col("torque_fluid") * col("omega"), ":", label="the fluid's")
    ax[0].set_xlabel("t [s]")
    ax[0].legend()
    for k, lab in [("ke_fluid", "kinetic, fluid"), ("ke_beads", "kinetic, beads"), ("thermal_beads", "beads' 3/2 rho T")]:
        ax[1].plot(t, col(k), label=lab)
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("J")
    ax[1].legend()
    for k, lab in [("dissipation_granular", "granular, as the temperature step removed it"), ("dissipation_viscous", "viscous, fluid"),
                   ("dissipation_drag", "drag")]:
        ax[2].plot(t, col(k), label=lab)
    ax[2].set_xlabel("t [s]")
    ax[2].set_ylabel("W")
    ax[2].legend()
    fig.tight_layout()
    out = os.path.join(run, "mill_timeseries.png")
    fig.savefig(out, dpi=110)
    print("wrote", out)


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    run = sys.argv[1]
    snaps = sorted(glob.glob(os.path.join(run, "snapshot_*.h5")))
    snap = sys.argv[2] if len(sys.argv) > 2 else (snaps[-1] if snaps else None)
    if snap:
        fields_figure(run, snap)
    series_figure(run)


if __name__ == "__main__":
    main()
