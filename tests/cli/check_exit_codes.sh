#!/usr/bin/env bash
# `slurry check` exits 0 on a valid scene and 2 on an invalid one, with the reason on stderr.
source "$(dirname "$0")/lib.sh"

for scene in "$SRC"/scenes/*.toml; do
  expect 0 "check $(basename "$scene")" -- "$SLURRY" check "$scene"
  grep_in "$WORK/out" "\[grid\]" "the resolved $(basename "$scene") is printed"
done

cat >"$WORK/bad.toml" <<'TOML'
[scene]
model = "advect"
[grid]
n = [32, 32]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
[time]
cfl = 1.5e3
t_ned = 2.0
TOML
expect 2 "check an invalid scene" -- "$SLURRY" check "$WORK/bad.toml"
grep_in "$WORK/err" "bad.toml:8:1: time.cfl: value = 1500 is out of range (0, 100]" "range error names file, line and key"
grep_in "$WORK/err" "bad.toml:9:1: time.t_ned: unknown key; did you mean 'time.t_end'?" "unknown key names the closest"
grep_in "$WORK/err" "2 problems); nothing was run" "all problems reported at once"
expect 2 "run refuses an invalid scene" -- "$SLURRY" run "$WORK/bad.toml" --out "$WORK/never"
[ ! -e "$WORK/never" ] && echo "ok: nothing written for an invalid scene" || { echo "FAIL: output written"; failures=$((failures+1)); }
expect 2 "check with a bad --set" -- "$SLURRY" check "$SRC/scenes/advect.toml" --set grid.n=3
grep_in "$WORK/err" "--set: grid.n: expected an array of integers, got an integer" "--set errors say so"
expect 2 "missing scene file" -- "$SLURRY" check "$WORK/none.toml"
grep_in "$WORK/err" "cannot open the scene file" "missing file is named"
expect 2 "no subcommand" -- "$SLURRY"
expect 2 "unknown subcommand" -- "$SLURRY" frobnicate
expect 2 "bad thread count" -- "$SLURRY" run "$SRC/scenes/advect.toml" --threads 0
expect 0 "help" -- "$SLURRY" --help
expect 0 "version" -- "$SLURRY" --version
finish
