#!/usr/bin/env bash
# Two arms of the column collapse over SEEDS packings: every phase fresh, the two arms of a
# seed run side by side (one per core, so their wall times compare). Prints per run and as
# mean +- sd the packing (grains after the trim, H_i, solid fraction, fabric zz), the collapse
# (repose angle, runout, H_f), what sleeping saved and what the run cost (fill steps and wall,
# run wall), with the machine and the load.
#   usage: bench/collapse_arms.sh [BUILD_DIR]
#   env: A, B (the arms' extra ex5 options), NAME_A, NAME_B (their names in the table),
#        SEEDS ("1 2 3"), OUT (BUILD/collapse-arms), OPTS (option file: reduced-lump.opts),
#        LIBRARY (build/demo/grains.h5, made by ./scripts/demo), EXTRA (options of both arms)
#   e.g. B="-sleep_velocity 0.005 -sleep_force 0.5" NAME_B=sleeping bench/collapse_arms.sh
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} seeds=${SEEDS:-1 2 3} out=${OUT:-$b/collapse-arms}
opts=${OPTS:-share/options/collapse/reduced-lump.opts} lib=${LIBRARY:-build/demo/grains.h5}
arm_a=${A:-} arm_b=${B:-} name_a=${NAME_A:-A} name_b=${NAME_B:-B}
[ -f "$lib" ] || { echo "no library $lib: run ./scripts/demo first (or give LIBRARY)" >&2; exit 2; }
mkdir -p "$out"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "command: A=\"$arm_a\" B=\"$arm_b\" SEEDS=\"$seeds\" OPTS=$opts EXTRA=\"${EXTRA:-}\" bench/collapse_arms.sh $b"
for k in $seeds; do
  for arm in a b; do
    n="$out/s$k-$arm" x=$arm_a
    [ $arm = b ] && x=$arm_b
    [ -f "$n.json" ] && continue
    rm -f "$n-packing.h5"*
    # shellcheck disable=SC2086
    nice "$b/bin/ex5" -options_file "$opts" -shape_library "$lib" -generator_seed "$k" $x ${EXTRA:-} \
      -collapse_packing "$n-packing.h5" -output_file "$n.h5" -summary "$n.json.part" > "$n.log" 2>&1 && mv "$n.json.part" "$n.json" &
  done
  wait
  rm -f "$out"/s"$k"-?-packing.h5 "$out"/s"$k"-?.h5 "$out"/s"$k"-?.xmf
  for arm in a b; do [ -f "$out/s$k-$arm.json" ] || { echo "seed $k arm $arm failed: see $out/s$k-$arm.log" >&2; exit 1; }; done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$name_a" "$name_b" $seeds <<'PY'
import json, statistics as st, sys
out, names, seeds = sys.argv[1], sys.argv[2:4], sys.argv[4:]
keys = [("n_initial", "grains", "{:.0f}"), ("initial_height", "H_i (m)", "{:.4f}"), ("solid_fraction", "solid fr.", "{:.3f}"),
        ("fab_z", "fabric zz", "{:.3f}"), ("repose_angle", "angle (deg)", "{:.1f}"), ("runout_ratio", "dL/L_i", "{:.2f}"),
        ("final_height", "H_f (m)", "{:.4f}"), ("lost", "lost", "{:.0f}"), ("el0", "major axis elev. initial (deg)", "{:.1f}"),
        ("el1", "final (deg)", "{:.1f}"), ("sleep_pairs_skipped", "pairs saved", "{:.3g}"),
        ("fill_steps", "fill steps", "{:.0f}"), ("fill_wall", "fill wall (s)", "{:.1f}"), ("wall_seconds", "run wall (s)", "{:.1f}")]
rows = {"a": [], "b": []}
for k in seeds:
    for arm in "ab":
        s = json.load(open(f"{out}/s{k}-{arm}.json"))
        s["fab_z"] = s.get("fabric_initial", [0, 0, 0])[2]
        s["el0"], s["el1"] = s.get("major_axis_elevation_initial", float("nan")), s.get("major_axis_elevation_final", float("nan"))
        s["fill_steps"], s["fill_wall"] = s["phases"]["fill"]["steps"], s["phases"]["fill"]["wall_seconds"]
        rows[arm].append(s)
print("| arm | seed | " + " | ".join(k[1] for k in keys) + " |")
print("|---|---|" + "---|" * len(keys))
for arm, name in zip("ab", names):
    for k, s in zip(seeds, rows[arm]):
        print(f"| {name} | {k} | " + " | ".join(fmt.format(s[key]) for key, _, fmt in keys) + " |")
for arm, name in zip("ab", names):
    cells = []
    for key, _, fmt in keys:
        v = [s[key] for s in rows[arm]]
        cells.append(fmt.format(st.mean(v)) + (" ± " + fmt.format(st.stdev(v)) if len(v) > 1 else ""))
    print(f"| {name} | mean ± sd | " + " | ".join(cells) + " |")
PY
