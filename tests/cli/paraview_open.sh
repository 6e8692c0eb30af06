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
# (2 m x 1.6 m); seen edge-on it would be a line. xvfb-run -a can hand pvbatch a display its Xvfb
# does not serve yet ("bad X server connection", pvbatch aborts: seen once in a CI dry run on
# 2026-12-25, the same test passing before and after): such a start is tried once more, any other
# failure is the test's. (expect sends this function's stderr to $WORK/err.)
render_picture() {
  xvfb-run -a pvbatch "$@" && return 0
  local code=$?
  grep -q 'bad X server connection' "$WORK/err" || return $code
  echo "retrying: the X server was not ready" >&2
  sleep 2
  xvfb-run -a pvbatch "$@"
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
finish
