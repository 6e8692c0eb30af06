#!/usr/bin/env bash
# The slurry.xmf of 2-D (advect, NS), axisymmetric and 3-D runs follows the XDMF rules ParaView's
# readers read (check_xdmf.py, no ParaView needed); and the checker rejects what those readers
# misplace: the old 2DCoRectMesh output (tests/cli/data, written by slurry before the fix for the
# same 2-D run) and files with the topology's or the origin's order reversed.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/xdmf_runs.sh"

PY=/usr/bin/python3
if ! $PY -c "import h5py, numpy" 2>/dev/null; then
  echo "FAIL: python3-h5py is not installed (scripts/test installs it)"
  exit 1
fi
CHECK="$SRC/tests/cli/check_xdmf.py"
make_xdmf_runs "$WORK"
for run in $XDMF_RUNS; do
  expect 0 "$run: slurry.xmf follows the rules" -- $PY "$CHECK" "$WORK/$run"
  cat "$WORK/out"
done

# reject NAME RUN PATTERN [SED]: a copy of RUN with slurry.xmf edited by SED (or replaced by the
# old fixture) fails the check, and the message names the rule (PATTERN).
reject() {
  local what=$1 run=$2 pattern=$3 edit=${4:-}
  rm -rf "$WORK/bad" && cp -r "$WORK/$run" "$WORK/bad"
  if [ -z "$edit" ]; then
    cp "$SRC/tests/cli/data/xdmf_old_2dcorectmesh.xmf" "$WORK/bad/slurry.xmf"
  else
    sed -i "$edit" "$WORK/bad/slurry.xmf"
    cmp -s "$WORK/$run/slurry.xmf" "$WORK/bad/slurry.xmf" && { echo "FAIL: $what: the edit changed nothing"; failures=$((failures + 1)); return; }
  fi
  expect 1 "rejects $what" -- $PY "$CHECK" "$WORK/bad"
  grep_in "$WORK/out" "$pattern" "the rule broken is named ($what)"
}
reject "the old 2DCoRectMesh output" cartesian2 "topology 2DCoRectMesh, not 3DCoRectMesh"
reject "nodes listed x y z" cartesian3 "the rule is nodes slowest first" 's/Dimensions="5 7 9"/Dimensions="9 7 5"/'
reject "the origin listed x y z" cartesian3 "the rule is z y x" \
  's/>1 0 -3.1415926535897931</>-3.1415926535897931 0 1</'
reject "the spacing listed x y z" cartesian2 "the rule is z y x" \
  's/>0.125 0.20000000000000001 0.125</>0.125 0.125 0.20000000000000001</'
reject "2-D cells declared (ny, nx)" cartesian2 "the rule is cells slowest first" 's/Dimensions="1 8 16"/Dimensions="8 16"/'
reject "a 2-D layer off z = 0" axisymmetric "one layer centred on z = 0" 's/>-0.015625 0 0.5</>0 0 0.5</'
reject "no velocity vector" axisymmetric "no velocity Vector" '/velocity \[m\/s\]/,/<\/Attribute>/d'
finish
