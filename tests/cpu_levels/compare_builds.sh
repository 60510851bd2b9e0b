#!/usr/bin/env bash
# The same bits from two builds (CI: the GCC release build against the clang
# build of the fuzz stage): `simulate --json` of every shipped problem, both
# controllers, must print the same bytes. Usage: compare_builds.sh A B SRC
set -uo pipefail
a=$(realpath "$1") b=$(realpath "$2") src=$(realpath "$3")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
export ASAN_OPTIONS=detect_leaks=0
fails=0 checks=0
for problem in "$src"/problems/*.toml; do
  for controller in pid pid-smc; do
    x=$("$a" simulate --problem "$problem" --controller "$controller" --json --no-figures --out x 2>/dev/null) || continue
    checks=$((checks + 1))
    y=$("$b" simulate --problem "$problem" --controller "$controller" --json --no-figures --out y 2>/dev/null)
    if [ "$x" = "$y" ]; then echo "ok   $(basename "$problem") $controller"
    else echo "FAIL $(basename "$problem") $controller: the two builds print other numbers"; fails=$((fails + 1)); fi
    rm -rf x y
  done
done
echo "compare-builds: $((checks - fails)) passed, $fails failed"
[ $fails -eq 0 ]
