#!/usr/bin/env bash
# Dam break against Martin & Moyce (1952) at two resolutions; front.csv of each and one chart.
# The finer run stops at t = 0.17 s: past it the run goes unstable in
# the air beside the thinning surge (docs/ns.md, known limits).
#   bench/run_dam_break.sh [OUT_DIR]      (default results/bench)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/bench}
mkdir -p "$out"
build/bin/slurry run scenes/dam_break.toml --set grid.n=[80,30] --set time.t_end=0.2 --set output.interval=0 \
  --out "$out/dam_break_80x30"
build/bin/slurry run scenes/dam_break.toml --set grid.n=[160,60] --set time.t_end=0.17 --set output.interval=0 \
  --out "$out/dam_break_160x60"
/usr/bin/python3 bench/plot_dam_break.py "$out/dam_break.png" 80x30="$out/dam_break_80x30/front.csv" \
  160x60="$out/dam_break_160x60/front.csv"
