#!/usr/bin/env python3
"""Charts of bench/mill_sweep.sh: plot_mill_sweep.py OUT_DIR (reads OUT_DIR/mill_sweep.csv and the
runs' last snapshots OUT_DIR/rpm_*/snapshot_*.h5; writes mill_sweep.png, mill_distributions.png)."""
import csv
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    out = sys.argv[1]
    rows = [r for r in csv.DictReader(open(os.path.join(out, "mill_sweep.csv"))) if r["exit"] == "0"]
    col = lambda k: np.array([float(r[k]) for r in rows])  # noqa: E731
    rpm, P = col("rpm"), col("power_W")
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    ax[0].plot(rpm, P, "o-", label="shaft power")
    ax[0].plot(rpm, -col("torque_beads_Nm") * rpm * 2 * np.pi / 60, "s--", label="of it: the beads'")
    ax[0].set_xlabel("rpm")
    ax[0].set_ylabel("W")
    ax[0].legend()
    ax[1].loglog(col("reynolds"), col("power_number"), "o-")
    ax[1].set_xlabel("Re = rho n D^2 / mu (suspension, disk diameter)")
    ax[1].set_ylabel("Np = P / (rho n^3 D^5)")
    ax[2].plot(rpm, 100 * col("energy_balance_residual"), "o-")
    ax[2].set_xlabel("rpm")
    ax[2].set_ylabel("energy balance residual [% of the shaft work]")
    fig.suptitle(f"closed lab mill, grid {rows[0]['grid']}, t = 0.1-0.2 s")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "mill_sweep.png"), dpi=110)
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    runs = [d for d in glob.glob(os.path.join(out, "rpm_*")) if os.path.isdir(d)]
    for run in sorted(runs, key=lambda s: int(s.rsplit("_", 1)[1])):
        snaps = sorted(glob.glob(os.path.join(run, "snapshot_*.h5")))
        if not snaps:
            continue
        with h5py.File(snaps[-1], "r") as f:
            r = f["grid/x"][...]
            dr = r[1] - r[0]
            dz = f["grid/y"][1] - f["grid/y"][0]
            V = np.tile(2 * np.pi * r * dr * dz, (f["grid/y"].shape[0], 1))
            tau, eps = f["fields/m_tau_b"][...], f["fields/m_gran_power"][...]
        label = run.rsplit("_", 1)[1] + " rpm"
        for a, q in ((ax[0], tau), (ax[1], eps)):
            m = q > 0
            a.hist(np.log10(q[m]), bins=40, weights=V[m] / V[m].sum(), histtype="step", label=label)
    ax[0].set_xlabel("log10 beads' shear stress [Pa]")
    ax[1].set_xlabel("log10 granular dissipation rate [W/m^3]")
    for a in ax:
        a.set_ylabel("volume fraction of the chamber")
        a.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "mill_distributions.png"), dpi=110)
    print("wrote", os.path.join(out, "mill_sweep.png"), "and mill_distributions.png")


if __name__ == "__main__":
    main()
