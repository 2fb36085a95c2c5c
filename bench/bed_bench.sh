#!/usr/bin/env bash
# Settled-bed benchmark: builds a bed of grains once (a checkpoint), then times
# STEPS steps of it on each rank count of RANKS, with the narrow-phase
# accelerations on and off (-narrow_coherence 0), one after the other in the
# same run. Prints the cost per contact and per particle-step, the speed-up over
# the run with the accelerations off, the machine and the load before and after.
# All runs must end in the same state (the accelerations are exact).
# Usage: bench/bed_bench.sh [build-dir]
#   env: SHAPE (ls | sh), LIBRARY (a shape library, FILE.h5: every grain its own template, as SHAPE; e.g. reef-rfsh -o), GRAINS (300), NODES (6000 for ls, 1000 for sh), DEGREE (sh: 10), EVAL (sh: exact | table),
#        STEPS (200), REPS (3: each run is repeated and the fastest kept; these machines are noisy), SETTLE (0.4 s), RANKS ("1 2"), MODES ("on off"), BOX_Z (0.3 m: height of the box the grains are released into)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
shape=${SHAPE:-ls} n=${GRAINS:-300} boxz=${BOX_Z:-0.3} reps=${REPS:-3} steps=${STEPS:-200} settle=${SETTLE:-0.4} ranks=${RANKS:-1 2} modes=${MODES:-on off}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out="$b/bench-bed"; mkdir -p "$out"
# The grains: one ellipsoid shared by all, or a library (the same grains as LS or SH,
# -shape_library_as, each with its own geometry, as in a bed of scanned or generated grains).
if [ -n "${LIBRARY:-}" ]; then
  [ -f "$LIBRARY" ] || { echo "LIBRARY $LIBRARY: no such file" >&2; exit 2; }
  src() { echo -shape_library "$LIBRARY" -shape_library_as "$1"; }
  lib="$(basename "$LIBRARY" .h5)_"
else
  src() { echo -shape_type "$1" -shape_"$1"_from ellipsoid -shape_"$1"_axes 0.005,0.004,0.0035; }
  lib=""
fi
case "$shape" in
  # shellcheck disable=SC2207
  ls) nodes=${NODES:-6000}; grain=($(src ls) -shape_ls_nodes "$nodes"); tag="${lib}ls_${nodes}" ;;
  sh) nodes=${NODES:-1000} deg=${DEGREE:-10} ev=${EVAL:-exact}
      # shellcheck disable=SC2207
      grain=($(src sh) -shape_sh_nodes "$nodes" -shape_sh_degree "$deg" -shape_sh_eval "$ev")
      tag="${lib}sh${deg}_${ev}_${nodes}" ;;
  *) echo "SHAPE must be ls or sh, got '$shape'" >&2; exit 2 ;;
esac
# A 0.1 x 0.08 m box as the paper's column; the bed is built once per shape and size.
scene=("${grain[@]}" -contact_type feng -contact_kn 2e5 -contact_kt 1e5 -contact_mu 0.7 -contact_damping_ratio 0.3
       -material_density 2780 -dt 1e-5 -n_particles "$n" -wall_box_hi 0.1,0.08,"$boxz" -generator_hi 0.1,0.08,"$(/usr/bin/python3 -c "print($boxz - 0.01)")" -dt_quiet)
bed="$out/bed_${n}_${tag}.h5"
# A bed another build wrote may hold shapes that differ in the last digit (an evaluator
# changed): the checkpoint is then refused as another scene, and the bed is built anew.
if [ -f "$bed" ] && ! "$b/bin/ex3" "${scene[@]}" -restart "$bed" -steps 0 -t_final 100 > "$out/check_${n}_${tag}.log" 2>&1; then
  if grep -q "another scene" "$out/check_${n}_${tag}.log"; then
    echo "the bed $bed was written for other shapes (another build): building it again"
    rm -f "$bed"
  else
    tail -20 "$out/check_${n}_${tag}.log" >&2; exit 1
  fi
fi
if [ ! -f "$bed" ]; then
  echo "building the bed: $n grains ($tag), ${settle} s"
  "$b/bin/ex3" "${scene[@]}" -t_final "$settle" -checkpoint "$bed" -summary "$out/settle_${n}_${tag}.json" -monitor_interval 5000 > "$out/settle_${n}_${tag}.log"
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "command: REPS=$reps SHAPE=$shape ${LIBRARY:+LIBRARY=$LIBRARY }GRAINS=$n NODES=$nodes ${deg:+DEGREE=$deg EVAL=$ev }BOX_Z=$boxz STEPS=$steps RANKS=\"$ranks\" MODES=\"$modes\" bench/bed_bench.sh $b"
for r in $ranks; do
  for m in $modes; do
    flag=(); [ "$m" = off ] && flag=(-narrow_coherence 0)
    [ "$r" -gt 1 ] && flag+=(-log_view ":$out/logview_${tag}_${r}_${m}.txt")
    for k in $(seq "$reps"); do
      mpiexec -n "$r" "$b/bin/ex3" "${scene[@]}" "${flag[@]}" -restart "$bed" -steps "$steps" -t_final 100 -summary "$out/run_${tag}_${r}_${m}_$k.json" \
        -final_state "$out/state_${tag}_${r}_${m}.csv" > "$out/run_${tag}_${r}_${m}.log"
    done
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$tag" "$steps" "$ranks" "$modes" "$reps" <<'PY'
import json, sys
out, tag, steps, ranks, modes, reps = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4].split(), sys.argv[5].split(), int(sys.argv[6])
runs = {(r, m): min((json.load(open(f"{out}/run_{tag}_{r}_{m}_{k}.json")) for k in range(1, reps + 1)), key=lambda s: s["wall_seconds"])
        for r in ranks for m in modes}
states = {k: open(f"{out}/state_{tag}_{k[0]}_{k[1]}.csv").read() for k in runs}
base = runs[(ranks[0], modes[-1])]["wall_seconds"]
print(f"| shape | ranks | accelerations | grains | contacts | ms / step | us per contact | us per particle-step | node evals / step | speed-up vs {ranks[0]} rank, {modes[-1]} |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (r, m), s in runs.items():
    t = s["wall_seconds"] / steps
    print(f"| {tag} | {r} | {m} | {s['n_particles']} | {s['contacts']} | {1e3 * t:.3g} | {1e6 * t / max(1, s['contacts']):.3g} | "
          f"{1e6 * t / s['n_particles']:.3g} | {s.get('narrow_evals', 0) / steps:.3g} | {base / s['wall_seconds']:.2f} |")
print("final states identical across rank counts and modes:", len(set(states.values())) == 1)
# Communication on more than one rank, from -log_view: ghost updates and migration
# (the events that move particle data between ranks) against the time loop.
import os, re
for (r, m) in runs:
    f = f"{out}/logview_{tag}_{r}_{m}.txt"
    if not os.path.exists(f):
        continue
    ev, stage = {}, None
    for line in open(f):
        w = line.split()
        if len(w) > 4 and w[0] in ("ReefGhosts", "ReefMigrate", "ReefNarrowPhase", "ReefContactLaw", "ReefWalls", "ReefIntegrate", "ReefBroadPhase"):
            ev[w[0]] = ev.get(w[0], 0) + float(w[3])  # max over ranks
    loop = runs[(r, m)]["wall_seconds"]
    comm = ev.get("ReefGhosts", 0) + ev.get("ReefMigrate", 0)
    eff = runs[(ranks[0], m)]["wall_seconds"] / (int(r) / int(ranks[0]) * loop) if (ranks[0], m) in runs else float("nan")
    print(f"{r} ranks, accelerations {m}: parallel efficiency {eff:.2f}; ghost updates + migration {comm:.3g} s of {loop:.3g} s ({100 * comm / loop:.1f} %); "
          + ", ".join(f"{k[4:]} {v:.3g} s" for k, v in sorted(ev.items())))
PY
