#!/usr/bin/env bash
# Set-up time of a run whose shape library is built as LS templates, with the template cache
# cold, warm and under another build option (docs/shape-library.md, "Template cache").
# Usage: bench/template_cache.sh [build-dir]   env: LIBRARY (BUILD/bench-bed/lib/gen300.h5, from
# bench/grain_library.sh), NODES (6000), OTHER (5000: the -shape_ls_nodes of the rebuild), GRAINS (300)
# Each run is ex3 with -steps 1: its wall time is the set-up plus one step and the output;
# the summary's wall_seconds (the time loop) is subtracted to give the set-up alone.
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} lib=${LIBRARY:-$b/bench-bed/lib/gen300.h5} nodes=${NODES:-6000} other=${OTHER:-5000} n=${GRAINS:-300}
[ -f "$lib" ] || { echo "LIBRARY $lib: no such file (bench/grain_library.sh $b makes it)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tcache.XXXXXX"); trap 'rm -rf "$work"' EXIT
scene=(-shape_library "$lib" -shape_library_as ls -contact_type feng -contact_kn 2e5 -contact_kt 1e5 -contact_mu 0.7 -material_density 2780
       -dt 1e-5 -n_particles "$n" -wall_box_hi 0.1,0.08,0.3 -generator_hi 0.1,0.08,0.29 -steps 1 -shape_cache "$work/" -shape_cache_view)
echo "command: LIBRARY=$lib NODES=$nodes OTHER=$other GRAINS=$n bench/template_cache.sh $b"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
run() { # tag, extra options
  local tag=$1; shift
  local t0 t1
  t0=$(date +%s.%N)
  "$b/bin/ex3" "${scene[@]}" "$@" -final_state "$work/$tag.csv" -summary "$work/$tag.json" > "$work/$tag.log" 2>&1
  t1=$(date +%s.%N)
  /usr/bin/python3 - "$tag" "$t0" "$t1" "$work/$tag.json" "$work/$tag.log" <<'PY'
import json, sys
tag, t0, t1, summ, log = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
loop = json.load(open(summ))["wall_seconds"]
line = [x.strip() for x in open(log) if x.startswith("template cache")]
print(f"{tag:8s} run {t1 - t0:7.2f} s  set-up {t1 - t0 - loop:7.2f} s  ({'; '.join(line) if line else 'no cache line'})")
PY
}
run cold -shape_ls_nodes "$nodes"
run warm -shape_ls_nodes "$nodes"
run other -shape_ls_nodes "$other"
ls -l "$work"/*.templates-*.h5 | awk '{print "cache file", $5, "bytes"}'
if cmp -s "$work/cold.csv" "$work/warm.csv"; then echo "final state warm = cold, bit for bit"; else echo "final state warm != cold"; exit 1; fi
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
