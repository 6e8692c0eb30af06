#!/usr/bin/env bash
# Enclosed rotating disk (scenes/rotating_disk.toml) against Daily & Nece's laminar regime I,
# C_M = 2 pi / (G Re), at Re = Omega a^2 / nu = 10, 100, 1000 on two grids, each to its steady
# state: the moment coefficient C_M = 2 |T| / (rho Omega^2 a^5) of the disk, the faces' share
# against the merged-layer (Couette) torque pi mu Omega a^4 / s, the housing's torque balance,
# steps and wall time in rotating_disk_runs.csv, charted in rotating_disk.png.
#   bench/run_rotating_disk.sh [OUT_DIR]      (default results/bench)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/bench}
mkdir -p "$out"
csv="$out/rotating_disk_runs.csv"
echo "Re,grid,steps,wall_s,C_M,C_M_regime_I,ratio,faces_over_couette,torque_imbalance,machine" > "$csv"
for mu in 1e-3 1e-4 1e-5; do
  for n in 84,10 168,20; do
    name=rotating_disk_${mu}_${n/,/x}
    build/bin/slurry run scenes/rotating_disk.toml --set ns.mu=$mu --set "grid.n=[$n]" --set time.t_end=200 --out "$out/$name" > "$out/$name.log" 2>&1
    s="$out/$name/summary.csv"
    get() { awk -F, -v k="$1" '$1 == k {print $2}' "$s"; }
    wall=$(grep -o 'wall [0-9.]* s' "$out/$name.log" | tail -1 | awk '{print $2}')
    awk -v mu="$mu" -v grid="${n/,/x}" -v steps="$(get steps)" -v wall="$wall" -v T="$(get torque_solids)" \
        -v Tz="$(get torque_solids_z_faces)" -v w1="$(get torque_x_hi)" -v w2="$(get torque_y_lo)" -v w3="$(get torque_y_hi)" \
        -v machine="$(nproc) cores $(uname -m)" 'BEGIN {
      a = 0.1; s = 0.005; G = s / a; pi = 3.141592653589793; Re = a * a / mu
      T = T < 0 ? -T : T; Tz = Tz < 0 ? -Tz : Tz
      cm = 2 * T / a ^ 5; cm1 = 2 * pi / (G * Re); imb = (w1 + w2 + w3 - T) / T
      printf "%g,%s,%s,%s,%.5g,%.5g,%.4f,%.4f,%.2g,%s\n", Re, grid, steps, wall, cm, cm1, cm / cm1, Tz / (pi * mu * a ^ 4 / s), imb, machine
    }' >> "$csv"
  done
done
cat "$csv"
/usr/bin/python3 bench/plot_rotating_disk.py "$out/rotating_disk.png" "$csv"
