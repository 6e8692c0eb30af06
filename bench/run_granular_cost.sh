#!/usr/bin/env bash
# Cost of the granular step per cell and step: a block of beads collapsing in a closed box
# (scenes/silo.toml without its outlet: falling, impact, spreading; dense, dilute and empty
# cells, Coulomb floor) at 128^2, 256^2 and 512^2, the first STEPS steps of each (--profile).
# Writes granular_cost.csv and granular_cost.png.
#   bench/run_granular_cost.sh [OUT_DIR]      (default results/bench_granular)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/bench_granular}
steps=${STEPS:-60}
grids=${GRIDS:-128 256 512}
mkdir -p "$out"
csv="$out/granular_cost.csv"
machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//;s/,/ /g')"
echo "n,cells,steps,ms_per_step,ns_per_cell_step,pressure_ms_per_step,predictor_ms_per_step,temperature_ms_per_step,worst_iterations,threads,machine" > "$csv"
for n in $grids; do
  mkdir -p "$out/runs"
  dir="$out/runs/box_$n"
  build/bin/slurry run scenes/silo.toml --out "$dir" --profile --set 'granular.outlet=[]' --set grid.n=["$n","$n"] \
    --set grid.hi=[0.1,0.1] --set granular.fill_hi=[0.04,0.08] --set boundary.x_hi.type=free_slip \
    --set 'granular.coulomb_walls=["y_lo"]' --set time.t_end=1.0 --set time.max_steps="$steps" --set output.interval=0 \
    > "$dir.log" 2>&1
  # A region's ms per step from the profile the log lists; a region missing from it stops the bench.
  ms() {
    local v
    v=$(grep -m1 "$1" "$dir.log" | sed 's/.* \([0-9.]*\) ms\/step/\1/')
    [ -n "$v" ] || { echo "run_granular_cost.sh: no profile region '$1' in $dir.log" >&2; return 1; }
    echo "$v"
  }
  step=$(ms "granular: step ")
  cells=$((n * n))
  ns=$(echo "$step * 1000000 / $cells" | bc -l)
  threads=$(grep -m1 -o '[0-9]* threads' "$dir.log" | tr -dc 0-9)
  worst=$(awk -F, '$1=="worst_solve_iterations"{print $2}' "$dir/summary.csv")
  pressure=$(ms 'granular: pressure correction')
  predictor=$(ms 'granular: predictor')
  temperature=$(ms 'granular: temperature')
  # The step's region holds the three solves' regions: a step shorter than their sum times only a
  # part of it (as "granular: step" did from 2026-12-18 to 12-25, around the momentum's prediction).
  if awk -v s="$step" -v a="$pressure" -v b="$predictor" -v c="$temperature" 'BEGIN {exit !(s < a + b + c)}'; then
    echo "run_granular_cost.sh: the step's region ($step ms) is shorter than its solves' ($pressure + $predictor + $temperature ms): it does not time the whole step" >&2
    exit 1
  fi
  echo "$n,$cells,$steps,$step,$(printf '%.1f' "$ns"),$pressure,$predictor,$temperature,$worst,$threads,$machine" >> "$csv"
  echo "granular cost: $n^2: $step ms/step, $(printf '%.1f' "$ns") ns per cell-step"
done
/usr/bin/python3 bench/plot_granular_cost.py "$csv" "$out/granular_cost.png"
