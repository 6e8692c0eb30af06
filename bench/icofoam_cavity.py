#!/usr/bin/python3
"""The peer of bench_cavity: OpenFOAM's icoFoam (Debian's `openfoam` package) on the same lid-driven
cavity, grid, Reynolds number and simulated end time, timed the same way.

The case is written from scratch (Debian ships no tutorials): the unit square, lid at y = 1 moving
at 1 m/s in +x, nu = 1/Re, one cell deep, blockMesh with N x N cells; icoFoam's PISO with the
tutorial's discretisation (Euler in time, Gauss linear for gradients, convection and Laplacian)
and solvers (PCG/DIC for p to 1e-6 with relTol 0.05, 0 on the final corrector; symmetric
Gauss-Seidel for U to 1e-5), fixed dt = co * h / U.

The steady-state measure is slurry's: max |u^{n+1} - u^n| / dt * L / U^2, from one more step after
the timed run. The centreline profiles are read from the last time's cell-centred U (cell index
i + N j) and compared with Ghia et al. at their 17 points, interpolated like slurry's
centerline_u.csv and centerline_v.csv (cell centres plus the wall values).

With --time-steps K, runs of K and 2K steps from rest are timed and the time to t_end is
extrapolated: the first run's time plus the marginal cost per step (their difference / K) for
the remaining steps. Residual and errors are then nan.

Usage: icofoam_cavity.py --n 64 --re 1000 --t-end 40 [--co 0.5] [--time-steps K] [--keep DIR]
Prints one CSV row: code,scheme,n,re,t_end,dt,steps,wall_s,residual,ghia_u,ghia_v,note
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ghia1982 import GHIA  # noqa: E402

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    object      {obj};
}}
"""


def write(path, cls, obj, body):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(HEADER.format(cls=cls, obj=obj) + body)


def make_case(case, n, re_, dt, t_start, t_end, write_interval):
    write(f"{case}/system/blockMeshDict", "dictionary", "blockMeshDict", f"""
convertToMeters 1;
vertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 0.1) (1 0 0.1) (1 1 0.1) (0 1 0.1));
blocks (hex (0 1 2 3 4 5 6 7) ({n} {n} 1) simpleGrading (1 1 1));
edges ();
boundary
(
    movingWall {{ type wall; faces ((3 7 6 2)); }}
    fixedWalls {{ type wall; faces ((0 4 7 3) (2 6 5 1) (1 5 4 0)); }}
    frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}
);
mergePatchPairs ();
""")
    write(f"{case}/system/controlDict", "dictionary", "controlDict", f"""
application icoFoam;
startFrom latestTime;
startTime {t_start};
stopAt endTime;
endTime {t_end!r};
deltaT {dt!r};
writeControl timeStep;
writeInterval {write_interval};
purgeWrite 0;
writeFormat ascii;
writePrecision 12;
writeCompression off;
timeFormat general;
timePrecision 12;
runTimeModifiable false;
""")
    write(f"{case}/system/fvSchemes", "dictionary", "fvSchemes", """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; grad(p) Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; }
laplacianSchemes { default Gauss linear orthogonal; }
interpolationSchemes { default linear; }
snGradSchemes { default orthogonal; }
""")
    write(f"{case}/system/fvSolution", "dictionary", "fvSolution", """
solvers
{
    p { solver PCG; preconditioner DIC; tolerance 1e-06; relTol 0.05; }
    pFinal { $p; relTol 0; }
    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }
}
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
""")
    write(f"{case}/constant/transportProperties", "dictionary", "transportProperties", f"""
nu [0 2 -1 0 0 0 0] {1.0 / re_!r};
""")
    write(f"{case}/0/U", "volVectorField", "U", """
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0 0 0);
boundaryField
{
    movingWall { type fixedValue; value uniform (1 0 0); }
    fixedWalls { type noSlip; }
    frontAndBack { type empty; }
}
""")
    write(f"{case}/0/p", "volScalarField", "p", """
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    movingWall { type zeroGradient; }
    fixedWalls { type zeroGradient; }
    frontAndBack { type empty; }
}
""")


def foam(cmd, case):
    env_cmd = f"source /usr/share/openfoam/etc/bashrc >/dev/null 2>&1; {cmd} -case {case}"
    r = subprocess.run(["bash", "-c", env_cmd], capture_output=True, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stdout[-3000:] + r.stderr[-3000:])
        raise SystemExit(f"{cmd} failed")
    return r.stdout


def read_u(case, time_name, n):
    text = open(f"{case}/{time_name}/U").read()
    m = re.search(r"internalField\s+nonuniform\s+List<vector>\s*(\d+)\s*\(", text)
    count = int(m.group(1))
    body = text[m.end():]
    vals = re.findall(r"\(([-0-9.eE+]+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\)", body[: body.index("\n)\n") + 3])
    a = np.array(vals[:count], dtype=float)
    return a[:, 0].reshape(n, n), a[:, 1].reshape(n, n)  # [j, i]


def time_dirs(case):
    out = []
    for d in os.listdir(case):
        try:
            out.append((float(d), d))
        except ValueError:
            pass
    return sorted(out)


def centreline_errors(u, v, n, re_):
    h = 1.0 / n
    c = (np.arange(n) + 0.5) * h
    mid = n // 2  # the centreline x = 0.5 falls on a face for even n: mean of the two columns
    if n % 2 == 0:
        uc = 0.5 * (u[:, mid - 1] + u[:, mid])
        vc = 0.5 * (v[mid - 1, :] + v[mid, :])
    else:
        uc, vc = u[:, mid], v[mid, :]
    ys = np.concatenate([[0.0], c, [1.0]])
    us = np.concatenate([[0.0], uc, [1.0]])
    xs = np.concatenate([[0.0], c, [1.0]])
    vs = np.concatenate([[0.0], vc, [0.0]])
    g = GHIA[int(re_)]
    eu = np.max(np.abs(np.interp(g["y"], ys, us) - g["u"]))
    ev = np.max(np.abs(np.interp(g["x"], xs, vs) - g["v"]))
    return eu, ev


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, required=True)
    ap.add_argument("--re", type=float, default=1000)
    ap.add_argument("--t-end", type=float, required=True)
    ap.add_argument("--co", type=float, default=0.5)
    ap.add_argument("--keep", default="")
    ap.add_argument("--time-steps", type=int, default=0)
    a = ap.parse_args()
    h = 1.0 / a.n
    steps = int(np.ceil(a.t_end / (a.co * h)))
    dt = a.t_end / steps
    case = a.keep or tempfile.mkdtemp(prefix="icofoam_cavity_")
    if os.path.exists(case):
        shutil.rmtree(case)
    if a.time_steps > 0:
        # Two timed runs from rest, K and 2K steps: their difference is the marginal cost of K
        # steps (start-up excluded), which prices the remaining steps.
        k = min(a.time_steps, steps // 2)
        walls = []
        for m in (k, 2 * k):
            if os.path.exists(case):
                shutil.rmtree(case)
            make_case(case, a.n, a.re, dt, 0, m * dt, m)
            foam("blockMesh", case)
            t0 = time.perf_counter()
            foam("icoFoam", case)
            walls.append(time.perf_counter() - t0)
        wall = walls[0] + (walls[1] - walls[0]) / k * (steps - k)
        print(f"icofoam,linear,{a.n},{int(a.re)},{a.t_end:.6g},{dt:.6g},{steps},{wall:.4f},nan,nan,nan,"
              f"extrapolated from {k} and {2 * k} steps")
        if not a.keep:
            shutil.rmtree(case)
        return
    make_case(case, a.n, a.re, dt, 0, a.t_end, steps)
    foam("blockMesh", case)
    t0 = time.perf_counter()
    foam("icoFoam", case)
    wall = time.perf_counter() - t0
    last = time_dirs(case)[-1]
    u1, v1 = read_u(case, last[1], a.n)
    # One more step, untimed, for the steady-state measure.
    make_case(case, a.n, a.re, dt, last[1], last[0] + dt, 1)
    foam("icoFoam", case)
    nxt = time_dirs(case)[-1]
    u2, v2 = read_u(case, nxt[1], a.n)
    residual = max(np.abs(u2 - u1).max(), np.abs(v2 - v1).max()) / dt
    eu, ev = centreline_errors(u1, v1, a.n, a.re)
    print(f"icofoam,linear,{a.n},{int(a.re)},{a.t_end:.6g},{dt:.6g},{steps},{wall:.4f},{residual:.4g},{eu:.5g},{ev:.5g},"
          f"{'steady' if residual < 1e-5 else 'not steady at t_end'}")
    if not a.keep:
        shutil.rmtree(case)


if __name__ == "__main__":
    main()
