#!/bin/bash
# Cost per contact of LS 6,000 nodes, SH degree 10 (table) and SH degree 10 (exact)
# on the settled 300-grain beds of bench/bed_bench.sh (built there first), restarted
# for STEPS steps each, the three alternating REPS times so that the VM's drift hits
# them alike. Prints us per contact and step for every run, and the load before and after.
#   usage: bench/shape_cost.sh BUILD_DIR      env: STEPS (3000), REPS (5), LIBRARY (FILE.h5: the beds of
#   bench/bed_bench.sh LIBRARY=FILE.h5, every grain its own template, in place of the one ellipsoid)
set -euo pipefail
b=${1:?usage: bench/shape_cost.sh BUILD_DIR}
steps=${STEPS:-3000} reps=${REPS:-5} out="$b/bench-bed"
common=(-contact_type feng -contact_kn 2e5 -contact_kt 1e5 -contact_mu 0.7 -contact_damping_ratio 0.3 -material_density 2780 -dt 1e-5
        -n_particles 300 -wall_box_hi 0.1,0.08,0.3 -generator_hi 0.1,0.08,0.29 -dt_quiet)
if [ -n "${LIBRARY:-}" ]; then # the same grains as LS and as SH, each with its own geometry
  src() { echo -shape_library "$LIBRARY" -shape_library_as "$1"; }
  pre="bed_300_$(basename "$LIBRARY" .h5)_"
else
  src() { echo -shape_type "$1" -shape_"$1"_from ellipsoid -shape_"$1"_axes 0.005,0.004,0.0035; }
  pre=bed_300_
fi
# shellcheck disable=SC2207
ls=($(src ls) -shape_ls_nodes 6000)
sh() { echo "$(src sh)" -shape_sh_nodes 1000 -shape_sh_degree 10 -shape_sh_eval "$1"; }
for bed in ${pre}ls_6000 ${pre}sh10_table_1000 ${pre}sh10_exact_1000; do
  [ -f "$out/$bed.h5" ] || { echo "no $out/$bed.h5: build it with bench/bed_bench.sh (SHAPE=ls, SHAPE=sh EVAL=table, SHAPE=sh EVAL=exact${LIBRARY:+, LIBRARY=$LIBRARY})" >&2; exit 2; }
done
run() { # name bed args...
  local name=$1 bed=$2; shift 2
  "$b/bin/ex3" "$@" "${common[@]}" -restart "$out/$bed.h5" -steps "$steps" -t_final 100 -summary "$out/cost_$name.json" > /dev/null ||
    { echo "ex3 failed on $out/$bed.h5; if it was written by another build, bench/bed_bench.sh (same SHAPE, EVAL, LIBRARY) builds it again" >&2; exit 1; }
  /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(f\"{sys.argv[2]:10s} {d['wall_seconds']/$steps/d['contacts']*1e6:.3f} us per contact ({d['contacts']} contacts, {d['wall_seconds']:.2f} s)\")" "$out/cost_$name.json" "$name"
}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for k in $(seq "$reps"); do
  run ls6000 "${pre}ls_6000" "${ls[@]}"
  # shellcheck disable=SC2046
  run sh_table "${pre}sh10_table_1000" $(sh table)
  # shellcheck disable=SC2046
  run sh_exact "${pre}sh10_exact_1000" $(sh exact)
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
