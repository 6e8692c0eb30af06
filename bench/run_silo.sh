#!/usr/bin/env bash
# Silo discharge against orifice width D (Beverloo): the 2-D slot and the axisymmetric silo of
# scenes/silo.toml, six widths each, 0.4 s each (the discharge is steady from about 0.15 s; the
# rate is the mean over the second half). Writes silo.csv (geometry, D, W, cost of each run),
# silo_fit.csv (W = C (D - k d)^n fitted, n against Beverloo's 3/2 and 5/2) and silo.png.
#   bench/run_silo.sh [OUT_DIR]            (default results/bench_silo)
#   GRID2D=100,200 GRIDAXI=50,200 bench/run_silo.sh ...   (finer grids; GEOMETRIES=slot: one of them)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/bench_silo}
grid2d=${GRID2D:-50,100}
gridaxi=${GRIDAXI:-25,100}
t_end=${T_END:-0.4}
# Widths in whole pairs of 2 mm cells, so that the discretised orifice is the named one
# (summary.csv's outlet_width is what the CSV records either way).
widths=${WIDTHS:-0.008 0.012 0.016 0.020 0.024 0.028}
mkdir -p "$out"
csv="$out/silo.csv"
echo "geometry,D_m,W,W_unit,wall_s,steps,cells,machine" > "$csv"
machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//;s/,/ /g')"
runs=${RUNS:-$out/runs}  # the runs' own folders (snapshots, logs); not part of the results
mkdir -p "$runs"
run() {  # geometry D dir --set ...
  local geo=$1 D=$2 dir=$3
  shift 3
  local t0 t1
  t0=$(date +%s.%N)
  build/bin/slurry run scenes/silo.toml --out "$dir" --set time.t_end="$t_end" --set output.interval=0 "$@" > "$dir.log" 2>&1
  t1=$(date +%s.%N)
  local W steps unit cells
  W=$(awk -F, '$1=="discharge_rate"{print $2}' "$dir/summary.csv")
  D=$(awk -F, '$1=="outlet_width"{print $2}' "$dir/summary.csv")
  if [ "$geo" = axisymmetric ]; then D=$(echo "2 * $D" | bc -l); fi  # the outlet's radius -> its diameter
  D=$(printf '%.4f' "$D")
  unit=$(awk -F, '$1=="discharge_rate"{print $3}' "$dir/summary.csv")
  steps=$(awk -F, '$1=="steps"{print $2}' "$dir/summary.csv")
  cells=$(grep -m1 -o '([0-9]* cells' "$dir.log" | tr -dc 0-9)
  echo "$geo,$D,$W,$unit,$(echo "$t1 - $t0" | bc -l | xargs printf '%.2f'),$steps,$cells,$machine" >> "$csv"
  echo "silo: $geo D = $D m: W = $W $unit"
}
geometries=${GEOMETRIES:-slot axisymmetric}
[[ " $geometries " == *" slot "* ]] && for D in $widths; do
  lo=$(printf '%.5f' "$(echo "0.05 - $D / 2" | bc -l)"); hi=$(printf '%.5f' "$(echo "0.05 + $D / 2" | bc -l)")
  run slot "$D" "$runs/slot_$D" --set grid.n=["$grid2d"] --set granular.outlet=["$lo","$hi"]
done
[[ " $geometries " == *" axisymmetric "* ]] && for D in $widths; do
  r=$(printf '%.5f' "$(echo "$D / 2" | bc -l)")
  run axisymmetric "$D" "$runs/axi_$D" --set grid.geometry=axisymmetric --set grid.n=["$gridaxi"] --set grid.hi=[0.05,0.2] \
    --set granular.fill_hi=[0.05,0.15] --set boundary.x_lo.type=axis --set 'granular.coulomb_walls=["x_hi","y_lo"]' \
    --set granular.outlet=[0.0,"$r"]
done
/usr/bin/python3 bench/plot_silo.py "$csv" "$out/silo_fit.csv" "$out/silo.png"
