#!/usr/bin/env bash
# The cavity speed-against-accuracy bench in one run on this machine: slurry (2 threads) over
# grids and schemes to the steady state, then icoFoam on the same grids and end times (one core;
# at 256^2 its time to the steady state is extrapolated from timed runs of 400 and 800 steps).
#   bench/run_cavity.sh [OUT_DIR]      (default results/bench)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/bench}
mkdir -p "$out"
peer=()
if command -v icoFoam >/dev/null; then peer=(--peer icofoam --peer-extrapolate 256); fi
build/bin/bench_cavity --re 1000 --n 32,64,128 --schemes upwind,minmod,van_leer,superbee,central,bcg --fine 256 \
  --threads 2 "${peer[@]}" --csv "$out/bench_cavity.csv"
