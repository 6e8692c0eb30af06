"""Draws the first and last snapshot of a 2-D slurry run side by side (PNG), from the HDF5
files as any user script would read them."""
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

out, png = sys.argv[1], sys.argv[2]
files = sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))
if not files:
    sys.exit(f"no snapshots in {out}")
fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), constrained_layout=True)
for ax, path in zip(axes, (files[0], files[-1])):
    with h5py.File(path, "r") as f:
        name = sorted(f["fields"].keys())[0]
        data = f["fields"][name][...]
        if data.ndim == 3:
            data = data[data.shape[0] // 2]
        lo, hi = f.attrs["lo"], f.attrs["hi"]
        im = ax.imshow(data, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="viridis",
                       vmin=0.0, vmax=1.0)
        ax.set_title(f"{name} at t = {f.attrs['time']:.3g} s (step {f.attrs['step']})")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
fig.colorbar(im, ax=axes, shrink=0.9)
fig.savefig(png, dpi=110)
print(f"slurry: wrote {png}")
