#!/usr/bin/env bash
# The contact-cost table of docs/benchmarks.md: settled beds (bench/bed_bench.sh)
# of LS grains (1,000 and 6,000 nodes) and SH grains (degree 5 and 10, exact and
# table, 1,000 nodes), 300 grains on 1 rank with the accelerations on and off and
# on 2 ranks, then 2,500 grains of LS 6,000 on 1 and 2 ranks. Each bed is built
# once (checkpoint under build/bench-bed) and reused. Run it on a quiet machine.
# Usage: bench/contact_cost.sh [build-dir]   env: STEPS (200), BIG (1: include the 2,500-grain bed)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
steps=${STEPS:-200}
out="$b/bench-bed/contact_cost.md"
mkdir -p "$b/bench-bed"
: > "$out"
run() { env "$@" STEPS="$steps" bash bench/bed_bench.sh "$b" | tee -a "$out"; echo >> "$out"; }
run SHAPE=ls NODES=1000 RANKS="1" MODES="on off"
run SHAPE=ls NODES=6000 RANKS="1 2" MODES="on off"
run SHAPE=sh DEGREE=5 EVAL=exact RANKS="1" MODES="on off"
run SHAPE=sh DEGREE=10 EVAL=exact RANKS="1 2" MODES="on off"
run SHAPE=sh DEGREE=10 EVAL=table RANKS="1" MODES="on off"
if [ "${BIG:-1}" = 1 ]; then
  # 2,500 grains need a taller box to be released (lattice of ~10 mm cells).
  run SHAPE=ls NODES=6000 GRAINS=2500 SETTLE=0.6 BOX_Z=0.5 RANKS="1 2" MODES="on off"
fi
echo "tables in $out"
