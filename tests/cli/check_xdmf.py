"""Checks a run's slurry.xmf against the XDMF rules ParaView's readers follow, and against the
snapshots it indexes: python3 check_xdmf.py OUT_DIR. Exits 1 naming the first rule broken.

The rules (XDMF 3, as both XDMFReader and Xdmf3Reader read them):
- a 3DCoRectMesh's Dimensions count nodes, slowest first: (nz + 1, ny + 1, nx + 1);
- ORIGIN_DXDYDZ gives the origin and then the spacing in the same order: (z, y, x);
- a cell-centred attribute declares the cell counts (nz, ny, nx), a Vector one with 3 appended.
slurry's own conventions on top: 2-D and axisymmetric grids are one cell layer, centred on z = 0,
in the x-y plane (r along x, z along y); names carry the unit ("u [m/s]"); each step has the
field-data value "time [s]"; an NS run has the Vector "velocity [m/s]", (u, v, 0) in 2-D and
axisymmetric, (u, v, w) in 3-D.
"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


class Broken(Exception):
    pass


def need(cond, what):
    if not cond:
        raise Broken(what)


def numbers(item, kind=float):
    return [kind(x) for x in item.text.split()]


def close(a, b):
    return len(a) == len(b) and all(abs(x - y) <= 1e-12 * max(1.0, abs(x), abs(y)) for x, y in zip(a, b))


def check_grid(out, g):
    name = g.get("Name")
    attrs = g.findall("Attribute")
    cells_attrs = [a for a in attrs if a.get("Center") == "Cell"]
    need(cells_attrs, f"{name}: no cell attributes")
    h5_file = cells_attrs[0].find("DataItem").text.strip().split(":")[0]
    with h5py.File(os.path.join(out, h5_file), "r") as f:
        n = [int(x) for x in f.attrs["n"]]  # x first
        lo = [float(x) for x in f.attrs["lo"]]
        hi = [float(x) for x in f.attrs["hi"]]
        geometry = f.attrs["geometry"].decode()
        time = float(f.attrs["time"])
    three = geometry == "cartesian3"
    h = [(hi[d] - lo[d]) / n[d] for d in range(3)]

    topo = g.find("Topology")
    need(topo is not None and topo.get("TopologyType") == "3DCoRectMesh",
         f"{name}: topology {topo.get('TopologyType') if topo is not None else None}, not 3DCoRectMesh "
         "(a 2DCoRectMesh is read by ParaView as the y-z plane)")
    nodes = [int(x) for x in topo.get("Dimensions").split()]
    need(nodes == [n[2] + 1, n[1] + 1, n[0] + 1],
         f"{name}: topology Dimensions {nodes}, the rule is nodes slowest first (z y x): "
         f"{[n[2] + 1, n[1] + 1, n[0] + 1]}")

    geo = g.find("Geometry")
    need(geo.get("GeometryType") == "ORIGIN_DXDYDZ", f"{name}: geometry {geo.get('GeometryType')}, not ORIGIN_DXDYDZ")
    items = geo.findall("DataItem")
    need(len(items) == 2 and all(i.get("Dimensions") == "3" for i in items),
         f"{name}: ORIGIN_DXDYDZ needs two DataItems of 3 values")
    origin, spacing = numbers(items[0]), numbers(items[1])
    need(len(origin) == 3 and len(spacing) == 3, f"{name}: origin {origin}, spacing {spacing}: 3 values each")
    need(close(origin[1:], [lo[1], lo[0]]) and close(spacing[1:], [h[1], h[0]]),
         f"{name}: origin {origin}, spacing {spacing}: the rule is z y x, so (., {lo[1]}, {lo[0]}) and "
         f"(., {h[1]}, {h[0]})")
    if three:
        need(close([origin[0], spacing[0]], [lo[2], h[2]]), f"{name}: z origin/spacing {origin[0]}, {spacing[0]}")
    else:
        need(spacing[0] > 0 and close([origin[0]], [-0.5 * spacing[0]]),
             f"{name}: a 2-D grid is one layer centred on z = 0, origin z {origin[0]}, dz {spacing[0]}")

    time_value = float(g.find("Time").get("Value"))
    need(close([time_value], [time]), f"{name}: Time {time_value}, the snapshot's time is {time}")
    fd = [a for a in attrs if a.get("Center") == "Grid"]
    need([a.get("Name") for a in fd] == ["time [s]"], f"{name}: field data {[a.get('Name') for a in fd]}")
    need(close(numbers(fd[0].find("DataItem")), [time]), f"{name}: field data time [s] is not {time}")

    cells = [n[2], n[1], n[0]]
    names = []
    with h5py.File(os.path.join(out, h5_file), "r") as f:
        for a in cells_attrs:
            item = a.find("DataItem")
            file, path = item.text.strip().split(":")
            need(file == h5_file, f"{name}: attributes of one step point into {h5_file} and {file}")
            kind = a.get("AttributeType")
            need(kind in ("Scalar", "Vector"), f"{name}: AttributeType {kind}")
            dims = [int(x) for x in item.get("Dimensions").split()]
            want = cells + ([3] if kind == "Vector" else [])
            need(dims == want, f"{name}: {path} declares {dims}, the rule is cells slowest first: {want}")
            need(path in f, f"{name}: {path} is not in {file}")
            data = f[path][...]
            need(list(data.shape) == dims or [1] + list(data.shape) == dims,
                 f"{name}: {path} has shape {data.shape}, declared {dims}")
            need(item.get("NumberType") == "Float" and item.get("Precision") == "8", f"{name}: {path} is not Float 8")
            unit = f[path].attrs["unit"].decode()
            want_name = f"{os.path.basename(path)} [{unit}]"
            need(a.get("Name") == want_name, f"{name}: attribute {a.get('Name')!r}, expected {want_name!r}")
            if kind == "Vector":
                need(path.startswith("/vectors/"), f"{name}: a Vector from {path}")
                comps = f[path].attrs["components"].decode().split()
                want_comps = ["u", "v", "w" if three else "0"] if path == "/vectors/velocity" else comps
                need(comps == want_comps, f"{name}: {path} components {comps}, expected {want_comps}")
                for c, comp in enumerate(comps):
                    ref = np.zeros(data.shape[:-1]) if comp == "0" else f["fields/" + comp][...]
                    need(np.array_equal(data[..., c], ref), f"{name}: {path} component {c} is not {comp}")
            else:
                need(path.startswith("/fields/"), f"{name}: a Scalar from {path}")
            names.append(a.get("Name"))
        model = f.attrs["model"].decode()
    if model == "ns":
        need("velocity [m/s]" in names, f"{name}: no velocity Vector in an {model} run")
    return time_value, names


def check(out):
    root = ET.parse(os.path.join(out, "slurry.xmf")).getroot()
    collection = root.find("./Domain/Grid")
    need(collection is not None and collection.get("CollectionType") == "Temporal", "no temporal collection")
    grids = collection.findall("Grid")
    need(grids, "no grids in the collection")
    times = []
    for g in grids:
        t, names = check_grid(out, g)
        times.append(t)
    need(all(a < b for a, b in zip(times, times[1:])), f"times {times} do not increase")
    return times, names


if __name__ == "__main__":
    try:
        times, names = check(sys.argv[1])
    except Broken as e:
        print(f"xdmf: {sys.argv[1]}: {e}")
        sys.exit(1)
    print(f"ok: {sys.argv[1]}/slurry.xmf: {len(times)} steps, t = {times}, arrays {names}")
