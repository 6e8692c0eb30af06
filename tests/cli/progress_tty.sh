#!/usr/bin/env bash
# On a terminal the progress is one redrawn bar (carriage returns, step, time, ETA), and the
# final messages clear it; `script` gives the run a pseudo-terminal.
source "$(dirname "$0")/lib.sh"
if ! command -v script >/dev/null; then
  echo "FAIL: script(1) from bsdutils is missing"
  exit 1
fi
script -qec "'$SLURRY' run '$SRC/scenes/advect.toml' --out '$WORK/run' --set grid.n=[256,256] --set output.interval=0" \
  "$WORK/typescript" >/dev/null 2>&1
code=$?
[ $code = 0 ] && echo "ok: run on a terminal" || { echo "FAIL: exit $code"; failures=$((failures+1)); }
tr '\r' '\n' <"$WORK/typescript" >"$WORK/lines"
grep_in "$WORK/lines" "^\[#*\.*\] *[0-9.]*%  step [0-9]*  t = .* s  dt = .* (advective CFL 0.4)  ETA" "the bar shows step, time, dt, limit and ETA"
bars=$(grep -c "ETA" "$WORK/lines")
[ "$bars" -ge 2 ] && echo "ok: the bar is redrawn ($bars times)" || { echo "FAIL: bar drawn $bars times"; failures=$((failures+1)); }
grep -q $'\r' "$WORK/typescript" && echo "ok: redrawn in place with carriage returns" || { echo "FAIL: no carriage return"; failures=$((failures+1)); }
grep_in "$WORK/lines" "slurry: finished step" "the closing line"
finish
