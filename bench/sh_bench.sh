#!/usr/bin/env bash
# Spherical-harmonic benchmarks: cost per SDF evaluation and per contact job
# (sphere baseline measured in the same run), then the degree study and its figure.
# Usage: bench/sh_bench.sh [build-dir]   (results in build-dir/bench-sh/)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
mkdir -p "$b/bench-sh"
"$b/bin/bench_sh" -mode cost -out "$b/bench-sh/sh_cost.csv"
"$b/bin/bench_sh" -mode study -out "$b/bench-sh/sh_fig10.csv"
/usr/bin/python3 scripts/plot_sh_fig10.py "$b/bench-sh/sh_fig10.csv" "$b/bench-sh/sh_fig10.png" "$b/bench-sh/sh_fig10.md"
echo "results in $b/bench-sh/"
