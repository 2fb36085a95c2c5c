#!/usr/bin/env bash
# CT pipeline benchmark (docs/benchmarks.md, section "CT pipeline").
#   bench/ct_bench.sh [BUILD_DIR] [WORK_DIR]
# 1. bench_ct: each stage's throughput on a 512^3 synthetic scan at 40 um.
# 2. reef-ctgen + reef-ct: the whole pipeline on the paper's scan size, 1250^3 voxels at
#    40 um (a 50 mm cylinder), with wall time and peak memory from /usr/bin/time -v.
# Needs about 20 GB of free memory and 8 GB of disk in WORK_DIR.
set -euo pipefail
B=${1:-build-ct}
W=${2:-/tmp/reef_ct_bench}
mkdir -p "$W"
"$B/bin/bench_ct" -n 512 -summary "$W/bench512.json" | tee "$W/bench512.log"
/usr/bin/time -v "$B/bin/reef-ctgen" -output "$W/scan1250" -ctgen_voxel 4e-5 -ctgen_cylinder_diameter 0.05 -ctgen_height 0.05 \
  -ctgen_nlump 18 -ctgen_nstick 6 -ctgen_gap 0.6e-3 -ctgen_seed 7 2> "$W/gen.time" | tee "$W/gen.log"
/usr/bin/time -v "$B/bin/reef-ct" -input "$W/scan1250.json" -scheme voids -summary "$W/sum1250.json" -ct_morph "$W/morph1250.json" \
  -ct_csv "$W/morph1250.csv" -ct_library "$W/lib1250.h5" -ct_ls_spacing 2e-4 2> "$W/ct.time" | tee "$W/ct.log"
grep -E "Elapsed|Maximum resident" "$W/gen.time" "$W/ct.time"
# default stages (Wiener, sample threshold): report only, see docs/ct-pipeline.md for the accuracy settings
/usr/bin/python3 scripts/ct_compare_truth.py "$W/sum1250.json" "$W/scan1250_truth.json" --tol-volume 0.06 --tol-porosity 0.04 || true
