#!/usr/bin/env bash
# A library of distinct grains for bench/bed_bench.sh (LIBRARY=...): a synthetic scan of
# 20 lump-like grains through the CT pipeline (SH degree 10 fits), then N virtual grains
# drawn from them by RF-SH. Every grain of a bed built from it has its own template, as in
# a bed of scanned or generated coral sand (the one-ellipsoid beds share one template).
# Usage: bench/grain_library.sh [build-dir]   env: N (300), SEED (3)
# Writes BUILD/bench-bed/lib/gen${N}.h5 (made in a temporary folder, moved in when complete).
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} n=${N:-300} seed=${SEED:-3}
out="$b/bench-bed/lib"; mkdir -p "$out"
tmp=$(mktemp -d "$out/tmp.XXXXXX"); trap 'rm -rf "$tmp"' EXIT
"$b/bin/reef-ctgen" -output "$tmp/scan" -ctgen_nlump 20 -ctgen_nstick 0 -ctgen_dmin 0.007 -ctgen_dmax 0.011 \
  -ctgen_voxel 2.5e-4 -ctgen_noise 0.02 -ctgen_gap 1e-3 -ctgen_seed 1 > "$tmp/ctgen.log"
"$b/bin/reef-ct" -input "$tmp/scan.json" -scheme filled -ct_ls_spacing 0 -morph_pores 0 -morph_roundness 0 -ct_sh_degree 10 \
  -summary "$tmp/ct.json" -ct_library "$tmp/scanned.h5" > "$tmp/ct.log"
"$b/bin/reef-rfsh" -source "$tmp/scanned.h5" -rfsh_skip_invalid -n "$n" -seed "$seed" -o "$tmp/gen$n.h5" -summary "$tmp/gen$n.json" > "$tmp/rfsh.log"
tail -6 "$tmp/rfsh.log"
mv "$tmp/gen$n.json" "$out/gen$n.json" && mv "$tmp/gen$n.h5" "$out/gen$n.h5"
echo "wrote $out/gen$n.h5"
