"""Opens a run's slurry.xmf in ParaView the way a user would, with both XDMF readers, and checks
that ParaView sees what the run wrote: pvpython check_paraview.py OUT_DIR.

- bounds: slurry's grid, x = slurry's x (r), y = slurry's y (z); in 3-D z = slurry's z, in 2-D
  the one-cell layer centred on z = 0;
- the cell count, the time steps, the array names (with units) and the field data "time [s]";
- the values, cell by cell, equal the snapshot's datasets (so no axis is transposed);
- in an NS run, "velocity [m/s]" is a 3-component array whose components are the fields, and
  Calculator and Stream Tracer take it directly.
Exits 1 naming what differs; prints what ParaView reported.
"""
import os
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview import simple as pv
from vtk.numpy_interface import dataset_adapter as dsa

out = sys.argv[1]
xmf = os.path.join(out, "slurry.xmf")
snapshots = sorted(f for f in os.listdir(out) if f.startswith("snapshot_") and f.endswith(".h5"))
failures = []


def need(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def near(a, b, tol=1e-6):  # ParaView reports bounds in single precision
    return len(a) == len(b) and all(abs(x - y) <= tol * max(1.0, abs(x), abs(y)) for x, y in zip(a, b))


with h5py.File(os.path.join(out, snapshots[-1]), "r") as f:
    n = [int(x) for x in f.attrs["n"]]
    lo = [float(x) for x in f.attrs["lo"]]
    hi = [float(x) for x in f.attrs["hi"]]
    three = f.attrs["geometry"].decode() == "cartesian3"
    model = f.attrs["model"].decode()
    fields = {k: (f["fields"][k][...], f["fields"][k].attrs["unit"].decode()) for k in f["fields"]}
    vectors = {k: (f["vectors"][k][...], f["vectors"][k].attrs["unit"].decode()) for k in f.get("vectors", {})}
times = []
for s in snapshots:
    with h5py.File(os.path.join(out, s), "r") as f:
        times.append(float(f.attrs["time"]))
h = [(hi[d] - lo[d]) / n[d] for d in range(3)]
dz = h[2] if three else min(h[0], h[1])
z = (lo[2], hi[2]) if three else (-0.5 * dz, 0.5 * dz)
want_bounds = [lo[0], hi[0], lo[1], hi[1], z[0], z[1]]
want_names = sorted([f"{k} [{u}]" for k, (_, u) in fields.items()] + [f"{k} [{u}]" for k, (_, u) in vectors.items()])

for reader_name in ("XDMFReader", "Xdmf3ReaderS"):
    if reader_name == "XDMFReader":
        r = pv.XDMFReader(FileNames=[xmf])
    else:
        r = pv.Xdmf3ReaderS(FileName=[xmf])
    r.UpdatePipelineInformation()
    steps = list(r.TimestepValues)
    r.UpdatePipeline(steps[-1])
    info = r.GetDataInformation()
    bounds = list(info.GetBounds())
    data = dsa.WrapDataObject(servermanager.Fetch(r))
    names = sorted(data.CellData.keys())
    print(f"{reader_name}: {os.path.basename(out)}: bounds {bounds}, {info.GetNumberOfCells()} cells, "
          f"steps {steps}, cell arrays {names}, field data "
          f"{ {k: np.asarray(data.FieldData[k]).tolist() for k in data.FieldData.keys()} }")
    tag = f"{reader_name} {os.path.basename(out)}"
    need(near(bounds, want_bounds), f"{tag}: bounds {bounds}, the run wrote {want_bounds}")
    need(info.GetNumberOfCells() == n[0] * n[1] * n[2], f"{tag}: {info.GetNumberOfCells()} cells, not {n[0] * n[1] * n[2]}")
    need(near(steps, times, 1e-12), f"{tag}: time steps {steps}, the run wrote {times}")
    need(names == want_names, f"{tag}: cell arrays {names}, the run wrote {want_names}")
    need(list(data.FieldData.keys()) == ["time [s]"] and near(np.asarray(data.FieldData["time [s]"]).tolist(), [times[-1]], 1e-12),
         f"{tag}: field data {list(data.FieldData.keys())}, expected time [s] = {times[-1]}")
    for k, (values, unit) in list(fields.items()) + list(vectors.items()):
        name = f"{k} [{unit}]"
        if name not in data.CellData.keys():
            continue
        got = np.asarray(data.CellData[name])
        want = values.reshape(got.shape) if values.size == got.size else None
        need(want is not None and np.array_equal(got, want), f"{tag}: {name} differs from the snapshot's values")
    if model == "ns":
        need("velocity [m/s]" in names, f"{tag}: no velocity vector")
        if "velocity [m/s]" in names:
            vel = np.asarray(data.CellData["velocity [m/s]"])
            need(vel.ndim == 2 and vel.shape[1] == 3, f"{tag}: velocity has shape {vel.shape}")
            comps = ["u", "v", "w" if three else None]
            for c, comp in enumerate(comps):
                ref = fields[comp][0].ravel() if comp else np.zeros(vel.shape[0])
                need(np.array_equal(vel[:, c], ref), f"{tag}: velocity component {c} is not {comp or 0}")
            calc = pv.Calculator(Input=r, AttributeType="Cell Data", ResultArrayName="speed",
                                 Function='mag("velocity [m/s]")')
            calc.UpdatePipeline(steps[-1])
            speed = calc.CellData["speed"].GetRange()
            want_speed = np.linalg.norm(vel, axis=1)
            need(near(list(speed), [want_speed.min(), want_speed.max()], 1e-9),
                 f"{tag}: Calculator mag(velocity) range {speed}, expected {want_speed.min()}, {want_speed.max()}")
            cd = pv.CellDatatoPointData(Input=r)
            cd.UpdatePipeline(steps[-1])  # without it, the tracer below finds no vectors
            st = pv.StreamTracer(Input=cd, SeedType="Line")
            st.Vectors = ["POINTS", "velocity [m/s]"]
            st.SeedType.Point1 = [lo[0] + 0.25 * (hi[0] - lo[0]), lo[1] + 0.3 * (hi[1] - lo[1]), 0.5 * (z[0] + z[1])]
            st.SeedType.Point2 = [lo[0] + 0.75 * (hi[0] - lo[0]), lo[1] + 0.7 * (hi[1] - lo[1]), 0.5 * (z[0] + z[1])]
            st.UpdatePipeline(steps[-1])
            print(f"{tag}: Calculator mag(velocity) range {speed}; Stream Tracer {st.GetDataInformation().GetNumberOfPoints()} points")
            need(st.GetDataInformation().GetNumberOfPoints() > 0, f"{tag}: Stream Tracer made no streamline")
            for p in (st, cd, calc):
                pv.Delete(p)
    pv.Delete(r)

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print(f"ok: ParaView reads {xmf} as the run wrote it, with both readers")
