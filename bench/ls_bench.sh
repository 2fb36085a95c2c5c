#!/usr/bin/env bash
# Level-set benchmarks: time per contact against node count and grid spacing
# (ellipsoid pair), the cost and effect of -shape_ls_void_nodes all|open|none on a
# porous grain, and the figure docs/figures/ls_cost.png.
# Usage: bench/ls_bench.sh [build-dir]   (results in build-dir/bench-ls/)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
mkdir -p "$b/bench-ls"
"$b/bin/bench_ls" -mode all -reps 200 -orientations 8 -summary "$b/bench-ls/ls_cost.json" -csv "$b/bench-ls/ls_cost.csv" | tee "$b/bench-ls/ls_cost.md"
/usr/bin/python3 bench/ls_plot.py "$b/bench-ls/ls_cost.csv" docs/figures/ls_cost.png
echo "results in $b/bench-ls/"
