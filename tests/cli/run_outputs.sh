#!/usr/bin/env bash
# `slurry run` writes snapshots that `slurry info`, h5py and the XDMF index agree on; progress
# lines appear when stderr is not a terminal; the summary holds the known-answer error.
source "$(dirname "$0")/lib.sh"

expect 0 "run the advect scene" -- "$SLURRY" run "$SRC/scenes/advect.toml" --out "$WORK/run" \
  --set grid.n=[64,64] --set output.interval=0.25 --set output.log_interval=1e-9 --threads 2
grep_in "$WORK/err" "slurry: step .* t = .* dt = .* (advective CFL 0.4)  ETA" "progress lines off a terminal"
grep_in "$WORK/err" "error_l1 = " "the known-answer error is logged"
for f in scene.toml slurry.xmf checkpoint.h5 summary.csv snapshot_000000.h5 snapshot_000004.h5; do
  [ -f "$WORK/run/$f" ] && echo "ok: $f written" || { echo "FAIL: $f missing"; failures=$((failures+1)); }
done
[ ! -e "$WORK/run/snapshot_000005.h5" ] && echo "ok: exactly five snapshots" || { echo "FAIL: extra snapshot"; failures=$((failures+1)); }
ls -a "$WORK/run" | grep -q '\.tmp' && { echo "FAIL: temporary file left"; failures=$((failures+1)); } || echo "ok: no temporary files left"

expect 0 "info on a snapshot" -- "$SLURRY" info "$WORK/run/snapshot_000004.h5"
grep_in "$WORK/out" "time 1 s, step" "info shows the time"
grep_in "$WORK/out" "c \[1\] shape (64, 64)" "info shows the field"
expect 0 "info with the scene" -- "$SLURRY" info --scene "$WORK/run/checkpoint.h5"
grep_in "$WORK/out" "model = 'advect'\|model = \"advect\"" "the resolved scene is stored"

# The resolved scene written beside the results reproduces the run.
expect 0 "the stored scene.toml is valid" -- "$SLURRY" check "$WORK/run/scene.toml"

# --profile: the table in the log and profile.csv, one "ns: step" region per step taken.
expect 0 "run with --profile" -- "$SLURRY" run "$SRC/scenes/cavity.toml" --out "$WORK/prof" --set grid.n=[16,16] \
  --set time.t_end=0.2 --profile
grep_in "$WORK/err" "slurry: profile (inclusive wall time per launch or region, over [1-9][0-9]* steps" "the profile's table is logged"
grep_in "$WORK/prof/profile.csv" "^name,calls,seconds,seconds_per_step$" "profile.csv has its header"
steps=$(awk -F, '$1 == "steps" {print $2}' "$WORK/prof/summary.csv")
calls=$(awk -F, '$1 == "\"ns: step\"" {print $2}' "$WORK/prof/profile.csv")
[ -n "$steps" ] && [ "$calls" = "$steps" ] && echo "ok: ns: step profiled once per step ($calls)" ||
  { echo "FAIL: ns: step profiled $calls times in $steps steps"; failures=$((failures+1)); }
# A scene that writes profiles of its own keeps them apart from the timing table (the granular
# scenes' y profile was written as profile.csv over it until 2026-12-25).
expect 0 "a granular run with --profile" -- "$SLURRY" run "$SRC/scenes/column.toml" --out "$WORK/gprof" \
  --set time.t_end=0.01 --set output.interval=0 --profile
grep_in "$WORK/gprof/profile.csv" "^name,calls,seconds,seconds_per_step$" "the granular run's profile.csv is the timing table"
grep_in "$WORK/gprof/profile.csv" "granular: step" "it times the granular step"
grep_in "$WORK/gprof/profile_y.csv" "^y,rho,P,T,u,v$" "its y profile is profile_y.csv"

PY=/usr/bin/python3
if ! $PY -c "import h5py, numpy" 2>/dev/null; then
  echo "FAIL: python3-h5py is not installed (scripts/test installs it)"
  failures=$((failures + 1))
else
  expect 0 "h5py reads the snapshots and the XDMF resolves" -- $PY "$SRC/tests/cli/check_outputs.py" "$WORK/run"
  cat "$WORK/out"
fi
finish
