#!/usr/bin/env bash
# The fill with and without -collapse_fill_ballistic on the reduced lump column
# (share/options/collapse/reduced-lump.opts, the demo's CT lumps): bench/collapse_arms.sh
# with the step-by-step fill as arm A and the closed-form fall as arm B.
#   usage: bench/fill_ballistic.sh [BUILD_DIR]   env: SEEDS ("1 2 3"), OUT (BUILD/fill-ballistic),
#          OPTS, LIBRARY, EXTRA (as bench/collapse_arms.sh; e.g. EXTRA="-collapse_fill_speed 0.05")
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
A="" B="-collapse_fill_ballistic" NAME_A="step by step" NAME_B=ballistic OUT=${OUT:-$b/fill-ballistic} exec bench/collapse_arms.sh "$b"
