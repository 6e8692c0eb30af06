#!/usr/bin/env bash
# SIGINT stops a run cleanly: a checkpoint is written, the exit status is 130, and the run
# resumes from it. A run killed outright (SIGKILL) leaves only complete files.
source "$(dirname "$0")/lib.sh"

"$SLURRY" run "$SRC/scenes/advect.toml" --out "$WORK/run" --set grid.n=[512,512] --set time.t_end=100 \
  --set output.interval=0.01 --threads 1 >"$WORK/out" 2>"$WORK/err" &
pid=$!
for _ in $(seq 1 100); do [ -f "$WORK/run/snapshot_000002.h5" ] && break; sleep 0.1; done
kill -INT $pid
wait $pid
code=$?
[ $code = 130 ] && echo "ok: SIGINT gives exit 130" || { echo "FAIL: SIGINT gave exit $code"; cat "$WORK/err"; failures=$((failures+1)); }
grep_in "$WORK/err" "interrupted at step .*resume with --restart" "the interruption says how to resume"
expect 0 "the checkpoint is readable" -- "$SLURRY" info "$WORK/run/checkpoint.h5"
step=$(sed -n 's/.*step \([0-9]*\).*/\1/p' "$WORK/out" | head -1)
expect 0 "resume from the checkpoint" -- "$SLURRY" run "$SRC/scenes/advect.toml" --out "$WORK/run" \
  --set grid.n=[512,512] --set time.t_end=100 --set output.interval=0.01 --set time.max_steps=$((step + 3)) \
  --restart "$WORK/run/checkpoint.h5"
grep_in "$WORK/err" "restarted from .* at step $step" "the restart resumes at the checkpoint's step"

"$SLURRY" run "$SRC/scenes/advect.toml" --out "$WORK/kill" --set grid.n=[512,512] --set time.t_end=100 \
  --set output.interval=0.002 --threads 1 >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 100); do [ -f "$WORK/kill/snapshot_000003.h5" ] && break; sleep 0.1; done
kill -KILL $pid
wait $pid 2>/dev/null
for f in "$WORK"/kill/*.h5; do
  "$SLURRY" info "$f" >/dev/null 2>&1 || { echo "FAIL: $f unreadable after SIGKILL"; failures=$((failures+1)); }
done
echo "ok: every .h5 left by a killed run is complete"
finish
