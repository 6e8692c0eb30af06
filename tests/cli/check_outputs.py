"""Reads a slurry output folder the way a user's script would: every snapshot through h5py, and
every dataset the XDMF index names, with the shape it declares."""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

out = sys.argv[1]
root = ET.parse(os.path.join(out, "slurry.xmf")).getroot()
grids = root.findall("./Domain/Grid/Grid")
assert grids, "no grids in the XDMF collection"
times = []
for g in grids:
    times.append(float(g.find("Time").get("Value")))
    topo = [int(x) for x in g.find("Topology").get("Dimensions").split()]
    for att in g.findall("Attribute"):
        item = att.find("DataItem")
        if att.get("Center") == "Grid":  # field data: the step's time
            assert att.get("Name") == "time [s]" and float(item.text) == times[-1], att.get("Name")
            continue
        file, path = item.text.strip().split(":")
        dims = tuple(int(x) for x in item.get("Dimensions").split())
        assert tuple(t - 1 for t in topo) == dims, (topo, dims)
        with h5py.File(os.path.join(out, file), "r") as f:
            data = f[path][...]
            # A 2-D dataset (ny, nx) is declared as one layer (1, ny, nx) of a 3-D mesh.
            assert data.shape == dims or (1,) + data.shape == dims, (path, data.shape, dims)
            assert np.all(np.isfinite(data))
            assert abs(f.attrs["time"] - times[-1]) < 1e-12
assert times == sorted(times), times
with h5py.File(os.path.join(out, "snapshot_000000.h5"), "r") as f:
    c = f["fields/c"][...]
    assert f["fields/c"].attrs["unit"] == b"1"
    assert f.attrs["model"] == b"advect"
    assert b"[grid]" in f.attrs["scene"]
    assert f["grid/x"].shape == (c.shape[1],)
    assert 0.0 <= c.min() and c.max() <= 1.0
print(f"ok: {len(grids)} snapshots at t = {times} read through h5py and the XDMF index")
