#!/usr/bin/env bash
# No input makes slurry crash: malformed scenes (text, binary, invalid UTF-8) and data files that
# are not slurry's exit 2 with an error, an output folder that cannot be made exits 1, never a
# signal (status >= 128) or an abort.
source "$(dirname "$0")/lib.sh"

n=0
rejected=0
# check_file FILE [PATTERN]: `slurry check FILE` must exit 2 with an error (matching PATTERN).
check_file() {
  n=$((n + 1))
  "$SLURRY" check "$1" >/dev/null 2>"$WORK/err"
  local code=$? want=${2:-error}
  if [ $code != 2 ] || ! grep -q -- "$want" "$WORK/err"; then
    echo "FAIL: input $n ($(basename "$1")) gave exit $code, expected 2 with '$want': $(head -c 80 "$1" | tr -c '[:print:]' '?')"
    head -5 "$WORK/err"
    failures=$((failures + 1))
  else
    rejected=$((rejected + 1))
  fi
}
try_check() {  # text (a bash string ends at a NUL: binary inputs go through check_file)
  printf '%s' "$1" >"$WORK/in$((n + 1)).toml"
  check_file "$WORK/in$((n + 1)).toml"
}
try_check ""
try_check "not toml at all {{{"
# Binary and invalid UTF-8, written by printf from escapes (never through a bash string, which
# ends at a NUL), each inside an otherwise valid scene: the parser must refuse the bytes
# themselves (a scene cut at the NUL, or with the bytes skipped, would be valid).
valid="$SRC/scenes/advect.toml"
bad() {  # NAME PRINTF-FORMAT [before]: the bytes after (or before) the valid scene
  if [ "${3:-}" = before ]; then { printf "$2"; cat "$valid"; } >"$WORK/$1.toml"
  else { cat "$valid"; printf "$2"; } >"$WORK/$1.toml"; fi
  check_file "$WORK/$1.toml" "TOML syntax error"
}
expect 0 "the scene the bad bytes go into is valid" -- "$SLURRY" check "$valid"
bad nul_line '\000\001\002\377\376\000\n'
bad nul_in_value 'title2 = "a\000b"\n'
bad nul_first '\000' before
# An executable's first 64 KiB (the binary under test, so its bytes change with every build): the
# parser refuses them by its syntax check or, where they happen to open more than 256 nested
# tables first (the Sanitize build's bytes did), by its nesting guard. Either is the parser's own
# refusal with the file and line.
{ cat "$valid"; head -c 65536 "$SLURRY"; } >"$WORK/elf.toml"
check_file "$WORK/elf.toml" 'TOML syntax error\|nest more than 256 levels deep'
bad utf8_string 'title2 = "\303\050"\n'                # a lead byte without its continuation
bad utf8_key '\377key = 1\n'
bad utf8_overlong '# \300\257\n'                       # an overlong '/' in a comment
bad utf8_continuation 'x = "\200"\n'                    # a lone continuation byte
bad utf16_bom '\377\376' before                        # UTF-16's byte-order mark
try_check "[scene]"
try_check $'[scene]\nmodel = 3'
try_check $'[[scene]]\nmodel = "advect"'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [1e400, 2]\nlo=[0.0,0.0]\nhi=[1.0,1.0]'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [99999999999999999999, 2]'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [100000, 100000]\nlo=[0.0,0.0]\nhi=[1.0,1.0]'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [8, 8]\nlo=[0.0,0.0]\nhi=[inf,1.0]'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [8, 8]\nlo=[0.0,0.0]\nhi=[nan,1.0]'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [[8], 8]\nlo=[0.0,0.0]\nhi=[1.0,1.0]'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [8, 8]\nlo=[0.0,0.0]\nhi=[1.0,1.0]\n[a.b.c.d.e.f.g]\nx=1'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [8, 8]\nlo=[0.0,0.0]\nhi=[1.0,1.0]\n[boundary]\nx_lo = "periodic"'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [1, 1]\nlo=[0.0,0.0]\nhi=[1.0,1.0]'
try_check $'[scene]\nmodel = "advect"\n[grid]\nn = [8, 8]\nlo=[0.0,0.0]\nhi=[1.0,1.0]\n[time]\nt_end = 1979-05-27'
try_check $'[scene]\nmodel = "adv\u00e9ct"'
[ "$rejected" = "$n" ] && echo "ok: all $n malformed scenes rejected with exit 2 and an error"

"$SLURRY" check "$WORK" >/dev/null 2>&1; code=$?
[ $code = 2 ] && echo "ok: a folder as scene gives 2" || { echo "FAIL: folder gave $code"; failures=$((failures+1)); }
for content in "" "garbage" "$(head -c 4096 /dev/urandom | base64)"; do
  printf '%s' "$content" >"$WORK/x.h5"
  expect 2 "info on a non-HDF5 file" -- "$SLURRY" info "$WORK/x.h5"
done
expect 2 "info on a missing file" -- "$SLURRY" info "$WORK/none.h5"
expect 1 "output folder that cannot be created" -- "$SLURRY" run "$SRC/scenes/advect.toml" --out /proc/slurry_no
# Each command's status on its own: the run that makes the snapshot, then the restart from it.
expect 0 "a short run to restart from" -- "$SLURRY" run "$SRC/scenes/advect.toml" --out "$WORK/r" --set grid.n=[16,16] \
  --set time.t_end=0.01
expect 2 "restart from a snapshot that is not a checkpoint" -- "$SLURRY" run "$SRC/scenes/advect.toml" --out "$WORK/r" \
  --set grid.n=[16,16] --restart "$WORK/r/snapshot_000000.h5"
finish
