#!/usr/bin/env bash
# docs/scene-keys.md is the output of `slurry keys`: every key documented, with its unit.
source "$(dirname "$0")/lib.sh"
expect 0 "slurry keys" -- "$SLURRY" keys
if diff -u "$SRC/docs/scene-keys.md" "$WORK/out" >"$WORK/diff"; then
  echo "ok: docs/scene-keys.md is up to date"
else
  echo "FAIL: docs/scene-keys.md differs from 'slurry keys' (regenerate: build/bin/slurry keys > docs/scene-keys.md)"
  head -30 "$WORK/diff"
  failures=$((failures + 1))
fi
finish
