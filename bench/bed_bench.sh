#!/usr/bin/env bash
# Settled-bed benchmark: builds a bed of level-set grains once (a checkpoint),
# then times N steps of it on RANKS ranks (default "1 2"), one after the other in
# the same run, and prints the cost per contact and per particle-step, the
# machine and the load before and after. The runs must end in the same state.
# Usage: bench/bed_bench.sh [build-dir]   env: GRAINS (300) NODES (6000) STEPS (200) SETTLE (0.4 s) RANKS ("1 2")
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
n=${GRAINS:-300} nodes=${NODES:-6000} steps=${STEPS:-200} settle=${SETTLE:-0.4} ranks=${RANKS:-1 2}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out="$b/bench-bed"; mkdir -p "$out"
scene=(-shape_type ls -shape_ls_from ellipsoid -shape_ls_axes 0.005,0.004,0.0035 -shape_ls_nodes "$nodes"
       -contact_type feng -contact_kn 2e5 -contact_kt 1e5 -contact_mu 0.7 -contact_damping_ratio 0.3
       -material_density 2780 -dt 1e-5 -n_particles "$n" -wall_box_hi 0.1,0.08,0.3 -generator_hi 0.1,0.08,0.29 -dt_quiet)
bed="$out/bed_${n}_${nodes}.h5"
if [ ! -f "$bed" ]; then
  echo "building the bed: $n grains, $nodes nodes, ${settle} s"
  "$b/bin/ex3" "${scene[@]}" -t_final "$settle" -checkpoint "$bed" -summary "$out/settle.json" > "$out/settle.log"
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $ranks; do
  mpiexec -n "$r" "$b/bin/ex3" "${scene[@]}" -restart "$bed" -steps "$steps" -summary "$out/run_$r.json" -final_state "$out/state_$r.csv" > "$out/run_$r.log"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$steps" $ranks <<'PY'
import json, sys
out, steps, ranks = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
r = {k: json.load(open(f"{out}/run_{k}.json")) for k in ranks}
states = {k: open(f"{out}/state_{k}.csv").read() for k in ranks}
print("| ranks | grains | contacts | s / step | us per contact | us per particle-step | speed-up |")
print("|---|---|---|---|---|---|---|")
for k, s in r.items():
    t = s["wall_seconds"] / steps
    print(f"| {k} | {s['n_particles']} | {s['contacts']} | {t:.4g} | {1e6 * t / max(1, s['contacts']):.3g} | {1e6 * t / s['n_particles']:.3g} | "
          f"{r[ranks[0]]['wall_seconds'] / s['wall_seconds']:.2f} |")
print("final states identical across rank counts:", len(set(states.values())) == 1)
PY
