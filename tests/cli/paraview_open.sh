#!/usr/bin/env bash
# ParaView (pvpython) opens the slurry.xmf of 2-D (advect, NS), axisymmetric and 3-D runs with
# XDMFReader and with Xdmf3ReaderS and sees what the run wrote (check_paraview.py); pvbatch under
# xvfb-run renders the 2-D run face-on (scripts/paraview_picture.py). Exits 77 (CTest: skipped) where
# pvpython, pvbatch or xvfb-run is missing: `scripts/test --paraview` installs them, and sets
# SLURRY_REQUIRE_PARAVIEW=1 so that a missing tool fails instead.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/xdmf_runs.sh"

for tool in pvpython pvbatch xvfb-run; do
  if ! command -v $tool >/dev/null; then
    echo "skipped: $tool is not installed (scripts/test --paraview installs it)"
    [ "${SLURRY_REQUIRE_PARAVIEW:-0}" = 1 ] && exit 1
    exit 77
  fi
done
make_xdmf_runs "$WORK"
for run in $XDMF_RUNS; do
  expect 0 "$run: ParaView reads what the run wrote" -- pvpython "$SRC/tests/cli/check_paraview.py" "$WORK/$run"
  grep -v '^$' "$WORK/out"
done

# The picture: face-on by default, so the field fills a rectangle of the domain's aspect
# (2 m x 1.6 m); seen edge-on it would be a line. pvbatch aborted now and then with "bad X server
# connection" under xvfb-run -a (CI dry runs on 2026-12-25: once on a quiet machine, twice in a
# row and once more in four tries on one whose cores ran mill runs besides): Xvfb resets when its
# last client disconnects, and drops a client that connected meanwhile (pvbatch probes the display
# and then opens its window), so it runs with -noreset (as pyvista's CI found, pyvista#9188). Such
# a start is still tried again, up to three more times with growing pauses; any other failure is
# the test's. (expect sends this function's stderr to $WORK/err; each retry says so there and on
# the test's output.)
render_picture() {
  local attempt code from
  for attempt in 1 2 3 4; do
    from=$(($(stat -c %s "$WORK/err") + 1))  # this attempt's messages start there
    xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch "$@" && return 0
    code=$?
    tail -c +$from "$WORK/err" | grep -q 'bad X server connection' || return $code
    [ $attempt = 4 ] && return $code
    echo "retrying ($attempt): the X server was not ready" | tee -a "$WORK/retries" >&2
    sleep $((2 * attempt))
  done
}
expect 0 "pvbatch renders the 2-D run" -- render_picture "$SRC/scripts/paraview_picture.py" \
  "$WORK/cartesian2" "$WORK/cartesian2.png"
expect 0 "the picture shows the x-y plane face-on" -- /usr/bin/python3 -c '
import sys
import matplotlib.image as mpimg
import numpy as np
img = mpimg.imread(sys.argv[1])[..., :3]
blue = (img[..., 2] > 0.4) & (img[..., 0] < 0.35)  # the low end of the colour map fills the domain
# rows and columns with 100 px of it or more: the domain, not the colour bar or the axes
rows, cols = np.nonzero(blue.sum(axis=1) >= 100)[0], np.nonzero(blue.sum(axis=0) >= 100)[0]
h, w = rows[-1] - rows[0] + 1, cols[-1] - cols[0] + 1
print(f"domain drawn {w} x {h} px, aspect {w / h:.3f}")
assert abs(w / h - 2.0 / 1.6) < 0.05 and w > 200, (w, h)
' "$WORK/cartesian2.png"
cat "$WORK/out"
[ -f "$WORK/retries" ] && cat "$WORK/retries"
finish
