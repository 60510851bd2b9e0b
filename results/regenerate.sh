#!/usr/bin/env bash
# Rewrites every committed result under results/ with the commands that made
# it, in dependency order (compare reads the tuning reports). Each folder is
# the command's default output folder unless --out names it. Run from the
# repository's top folder with a release build: bash results/regenerate.sh
# [path/to/armtune]. On 2 cores it takes about 15 minutes, most of it the
# robust PUMA 560 tune. The outputs do not depend on the CPU, the thread count
# or the number of MPI ranks (docs/design.md, "Reproducible bits").
set -euo pipefail
cd "$(dirname "$0")/.."
a=${1:-./build/armtune}
run() { echo "+ armtune $*" >&2; "$a" "$@" >/dev/null; }

for n in 1 2; do
  run simulate --set $n
  run simulate --set $n --rtol 1e-3 --atol 1e-6 --out results/set$n/simulate-ode45-defaults
  run simulate --set $n --model paper-printed --out results/set$n/simulate-paper-printed
  for c in pid pid-smc; do
    run tune --set $n --controller $c
    run tune --set $n --controller $c --robust
  done
  run pareto --set $n
  run pareto --set $n --objectives ise,chattering_tv
done
for p in set1-settling set2-quintic set2-sine set2-waypoints; do
  case $p in set2-*) run simulate --problem problems/$p.toml ;; esac
  for c in pid pid-smc; do run tune --problem problems/$p.toml --controller $c; done
done
for p in planar3 puma560 panda; do run tune --problem problems/$p.toml; done
run tune --problem problems/puma560-unlimited.toml --controller pid
run tune --problem problems/puma560-drives.toml --controller pid
run tune --problem problems/puma560-drives.toml --controller pid --robust
for p in set1 set2 set1-settling set2-quintic set2-sine set2-waypoints puma560-drives; do
  run compare --problem problems/$p.toml
done
# The identification example: logs from a simulated "real" PUMA 560, identified, tuned (about 15 min).
python3 examples/identification/puma560.py --armtune "$a"
