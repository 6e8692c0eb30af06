#!/usr/bin/env bash
# The whole bench_poisson matrix in one run on this machine: slurry, Eigen and hypre in one
# process (slurry on 2 threads), then hypre again under mpirun -np 2; one CSV, one chart.
#   bench/run_poisson.sh [OUT_DIR]      (default results/bench)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/bench}
mkdir -p "$out"
rm -f "$out/bench_poisson.csv"
build/bin/bench_poisson --threads 2 --csv "$out/bench_poisson.csv"
if command -v mpirun >/dev/null; then
  mpirun --allow-run-as-root --oversubscribe -np 2 build/bin/bench_poisson --csv "$out/bench_poisson.csv"
fi
/usr/bin/python3 bench/plot_poisson.py "$out/bench_poisson.csv"
