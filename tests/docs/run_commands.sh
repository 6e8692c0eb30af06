#!/usr/bin/env bash
# Every command the README and docs/tutorial.md show is run here, so that the docs cannot drift
# from the code: each ```sh block as a script, in order, in a scratch copy of scripts/, scenes/
# and bench/ whose build/bin/slurry runs the real binary at a quick resolution (a coarse grid
# appended to each `run` and `check`; times as written, so the snapshots the tutorial names
# exist), and the tutorial's exit-status table, each example with the status its row gives.
#   - `scripts/demo` runs with SLURRY_PREBUILT=1 (the binary is built; nothing is installed).
#   - `scripts/test` is not run from inside the test suite it runs: CI runs it (.ci/run).
#   - The benchmark scripts (README, "Benchmarks") run for minutes to hours against peers that
#     need Debian packages the build does not: each must exist and parse (bash -n); the two
#     benchmark binaries the README calls run at a small size.
#   - A line whose comment says "exit N" must exit N. (A '#' inside quotes would cut the command
#     there: the docs have none.) The quick grid comes after a command's own grid.n and wins.
#   tests/docs/run_commands.sh SOURCE_DIR BUILD_BIN_DIR [BENCH]
#   BENCH 1 (default): the benchmark binaries are built and must run; 0 (a build without
#   SLURRY_BENCH, as the sanitizers' is): their lines are left to the build that has them.
set -uo pipefail
root=${1:?source dir}
bin=${2:?build/bin dir}
bench=${3:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$root/scripts" "$root/scenes" "$root/bench" "$work/"
mkdir -p "$work/build/bin"
# The quick resolution of each shipped scene (grid.n), appended after the command's own keys.
cat > "$work/build/bin/slurry" <<EOF
#!/usr/bin/env bash
real="$bin/slurry"
quick=()
if [[ \${1:-} == run || \${1:-} == check ]]; then
  case "\${2:-}" in
    *mill.toml) quick=(--set "grid.n=[10,40]") ;;
    *chute.toml) quick=(--set "grid.n=[40,8]") ;;
    *advect.toml) quick=(--set "grid.n=[32,32]") ;;
    *cavity.toml) quick=(--set "grid.n=[16,16]") ;;
  esac
fi
exec "\$real" "\$@" "\${quick[@]}"
EOF
chmod +x "$work/build/bin/slurry"
for b in bench_parallel bench_poisson; do
  if [ -x "$bin/$b" ]; then ln -s "$bin/$b" "$work/build/bin/$b"
  elif [ "$bench" = 1 ]; then echo "docs: $bin/$b is not built"; exit 1
  fi
done
fail=0
ran=0

# The ```sh blocks of a markdown file, one file per block (block_<doc>_<n>.sh).
extract() {
  local doc=$1 tag=$2
  awk -v out="$work/block_${tag}_" '
    /^```sh/ { n++; f = out sprintf("%02d", n) ".sh"; printf "" > f; inside = 1; next }
    /^```/ { inside = 0; next }
    inside { print >> f }' "$root/$doc"
}
extract README.md readme
extract docs/tutorial.md tutorial

# One block as a script: a line commented "exit N" must exit N; scripts/test is left to CI; the
# benchmark lines are checked for existence and syntax; every other line must succeed.
run_block() {
  local block=$1 script="$work/run_$(basename "$1")"
  {
    echo "set -e"
    echo "cd '$work'"
    while IFS= read -r line; do
      local cmd=${line%%#*}
      cmd=${cmd%"${cmd##*[![:space:]]}"}
      if [[ $line =~ ^scripts/test ]]; then
        echo "echo 'docs: scripts/test is what CI runs (.ci/run): not from inside the tests'"
      elif [[ $line =~ ^scripts/demo ]]; then
        echo "SLURRY_PREBUILT=1 $cmd"
      elif [[ $line =~ (^|[[:space:]])bench/[a-z_]+\.sh ]]; then
        local sh
        sh=$(grep -oE 'bench/[a-z_]+\.sh' <<<"$line" | head -1)
        echo "test -x '$sh' && bash -n '$sh' && echo 'docs: $sh exists and parses (not run: minutes to hours, peers)'"
      elif [[ $line =~ ^build/bin/bench_ && $bench != 1 ]]; then
        echo "echo 'docs: ${cmd%% *} not built here (no SLURRY_BENCH): the Release build runs it'"
      elif [[ $line =~ ^build/bin/bench_poisson ]]; then
        echo "build/bin/bench_poisson --dim 2 --n 64 --coef jump6 --solver mgpcg > /dev/null"
      elif [[ $line =~ ^build/bin/bench_parallel ]]; then
        echo "build/bin/bench_parallel --n 4096 --reps 2 > /dev/null"
      elif [[ $line =~ \#.*exit\ ([0-9]+) ]]; then
        echo "rc=0; $cmd > /dev/null 2>&1 || rc=\$?; [ \$rc -eq ${BASH_REMATCH[1]} ] || { echo 'docs: expected exit ${BASH_REMATCH[1]}, got '\$rc': $cmd'; exit 1; }"
      else
        echo "$line"
      fi
    done < "$block"
  } > "$script"
  ran=$((ran + 1))
  if ! bash "$script" > "$script.log" 2>&1; then
    echo "docs: a block of $(basename "$block") failed:"
    cat "$block"
    echo "--- its output (last 30 lines):"
    tail -30 "$script.log"
    fail=1
  fi
}
for b in "$work"/block_readme_*.sh "$work"/block_tutorial_*.sh; do run_block "$b"; done

# What the tutorial says the demo leaves in results/mill/.
for f in snapshot_000000.h5 slurry.xmf checkpoint.h5 mill.csv summary.csv scene.toml mill_fields.png mill_timeseries.png; do
  grep -q "\`$f\`" "$root/docs/tutorial.md" || { echo "docs: the test's list names $f, which the tutorial no longer does"; fail=1; }
  [ -f "$work/results/mill/$f" ] || { echo "docs: the tutorial says the demo leaves results/mill/$f; it is not there"; fail=1; }
done

# The exit-status table: each row's example (`slurry ...`) with its status.
while IFS='|' read -r _ code _ example _; do
  code=${code// /}
  cmd=$(grep -oE '`slurry [^`]*`' <<<"$example" | tr -d '`')
  [[ -z $cmd || ! $code =~ ^[0-9]+$ ]] && continue
  ran=$((ran + 1))
  rc=0
  (cd "$work" && eval "build/bin/$cmd" > "$work/table.log" 2>&1) || rc=$?
  if [ "$rc" -ne "$code" ]; then
    echo "docs: the tutorial's table gives exit $code for '$cmd'; it exited $rc"
    tail -5 "$work/table.log"
    fail=1
  fi
done < <(grep -E '^\| [0-9]+ \|' "$root/docs/tutorial.md")

blocks=$(( $(grep -c '^```sh' "$root/README.md") + $(grep -c '^```sh' "$root/docs/tutorial.md") ))
rows=$(grep -E '^\| [0-9]+ \|' "$root/docs/tutorial.md" | grep -c '`slurry ')
echo "docs: $ran blocks and table rows run ($blocks blocks, $rows rows with an example)"
[ "$ran" -eq $((blocks + rows)) ] || { echo "docs: the docs hold $((blocks + rows)), $ran ran: the extraction broke"; fail=1; }
exit $fail
