#!/usr/bin/env bash
# docs/equations.md stays true to the code: every `path:function` it names is a file of the
# repository in which the function is defined (its name followed by "(" on a line that is not a
# call inside an expression: "name(" or "::name(" anywhere, checked loosely), and every test name
# (`area.name`) is a TEST_CASE of tests/ or a CTest test of tests/CMakeLists.txt.
#   tests/docs/equations_table.sh SOURCE_DIR
set -uo pipefail
root=${1:?source dir}
doc="$root/docs/equations.md"
fail=0
[ -f "$doc" ] || { echo "no $doc"; exit 1; }
# path:function pairs
while IFS= read -r ref; do
  path=${ref%%:*}
  fn=${ref##*:}
  if [ ! -f "$root/$path" ]; then
    echo "docs/equations.md names $path, which does not exist"; fail=1; continue
  fi
  if ! grep -Eq "(^|[^A-Za-z0-9_])$fn[[:space:]]*\(" "$root/$path"; then
    echo "docs/equations.md names $fn in $path, which is not there"; fail=1
  fi
done < <(grep -o '`[a-z_/]*\.[ch]pp:[A-Za-z_][A-Za-z0-9_]*`' "$doc" | tr -d '`' | sort -u)
# test names
tests=$(grep -rhoE 'TEST_CASE\("[^"]+"' "$root/tests" | sed 's/TEST_CASE("//; s/"$//' | sort -u)
while IFS= read -r t; do
  if ! grep -qxF "$t" <<<"$tests"; then
    echo "docs/equations.md names the test $t, which does not exist"; fail=1
  fi
done < <(grep -oE '`(chute|granular|mill|drag|ns|vof|mg|core)\.[a-z0-9_]+`' "$doc" | tr -d '`' | sort -u)
n=$(grep -c '^| ' "$doc")
[ $fail -eq 0 ] && echo "docs/equations.md: every file, function and test of its $n table rows exists"
exit $fail
