#!/usr/bin/env bash
# The same bits on other x86-64 CPUs (docs/design.md, "Reproducible bits").
# Runs armtune natively and under qemu-user emulating another CPU level, and
# compares:
#   simulate  `simulate --json` of every shipped problem, both controllers:
#             the emulated run must print exactly the native bytes;
#   verify    `verify` of the committed tuning reports named (every number to
#             1e-9 against the report, as verify checks it).
# Usage: check.sh ARMTUNE SOURCE_DIR CPU simulate
#        check.sh ARMTUNE SOURCE_DIR CPU verify REPORT...
# CPU: a qemu -cpu model (qemu64 = the x86-64 baseline, no FMA; Haswell =
# AVX2 + FMA). Exit 77 (skipped) when qemu-x86_64 is missing.
set -uo pipefail
bin=$1 src=$2 cpu=$3 what=$4
shift 4
qemu=$(command -v qemu-x86_64 || true)
if [ -z "$qemu" ]; then
  echo "qemu-x86_64 not found (Debian package qemu-user): skipped"
  exit 77
fi
# Haswell's level is x86-64-v3, whose kernel variants (target_clones) a host
# of that level but not of x86-64-v4 (AVX-512) runs natively: the native test
# suite then runs exactly the code this would emulate, libm builds included
# (pinned alike), so it is skipped there. ld.so names the levels the host
# supports.
if [ "$cpu" = Haswell ]; then
  levels=$(/lib64/ld-linux-x86-64.so.2 --help 2>/dev/null | grep -E '^ *x86-64-v[0-9]+ \(supported' || true)
  if echo "$levels" | grep -q 'x86-64-v3' && ! echo "$levels" | grep -q 'x86-64-v4'; then
    echo "this machine is x86-64-v3 without v4: it runs Haswell's kernel variants natively, so the native tests cover them: skipped"
    exit 77
  fi
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
# With glibc's math builds pinned already, armtune does not start itself
# again (which under qemu-user would run the second start natively, on this
# machine's CPU, and test nothing): it runs emulated from start to end, with
# the math builds a real CPU of that level would run after its restart.
emulated() { GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4 "$qemu" -cpu "$cpu" "$bin" "$@" 2>"$work/qemu-stderr"; }
fails=0 checks=0
case $what in
  simulate)
    for problem in "$src"/problems/*.toml; do
      for controller in pid pid-smc; do
        checks=$((checks + 1))
        name="$(basename "$problem" .toml) $controller"
        native=$("$bin" simulate --problem "$problem" --controller "$controller" --json --no-figures --out n 2>"$work/err")
        rc=$?
        if [ $rc -ne 0 ]; then
          # A problem without this controller's gains: both runs must refuse it alike.
          emulated simulate --problem "$problem" --controller "$controller" --json --no-figures --out q >/dev/null
          if [ $? -ne $rc ]; then echo "FAIL $name: exit $rc natively, another under -cpu $cpu"; fails=$((fails + 1)); fi
          continue
        fi
        other=$(emulated simulate --problem "$problem" --controller "$controller" --json --no-figures --out q)
        if [ "$native" != "$other" ]; then
          echo "FAIL $name: simulate --json differs under -cpu $cpu"
          diff <(echo "$native" | tr ',' '\n') <(echo "$other" | tr ',' '\n') | head -20
          fails=$((fails + 1))
        else
          echo "ok   $name"
        fi
        rm -rf n q
      done
    done
    ;;
  verify | verify-nominal)
    # verify-nominal: the report's nominal runs only (its robust section left
    # out), for a report whose robust validation would take many minutes
    # emulated.
    for report in "$@"; do
      checks=$((checks + 1))
      input=$report label="verify $report"
      if [ "$what" = verify-nominal ]; then
        input="$work/nominal.json" label="verify (nominal runs) $report"
        python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); r.pop("robust",None); json.dump(r,open(sys.argv[2],"w"))' \
          "$report" "$input"
      fi
      if out=$(emulated verify "$input" 2>&1); then
        echo "ok   $label"
      else
        echo "FAIL $label under -cpu $cpu:"
        echo "$out" | head -20
        fails=$((fails + 1))
      fi
    done
    ;;
  *) echo "check.sh: unknown check '$what'"; exit 2 ;;
esac
echo "$((checks - fails)) passed, $fails failed"
[ $fails -eq 0 ]
