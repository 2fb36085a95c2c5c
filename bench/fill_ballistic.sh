#!/usr/bin/env bash
# The fill with and without -collapse_fill_ballistic on the reduced lump column
# (share/options/collapse/reduced-lump.opts, the demo's CT lumps): SEEDS packings each way,
# every phase fresh, two runs at a time (one per core). Prints per run and as mean +- sd the
# packing (grains after the trim, H_i, solid fraction, fabric), the collapse it gives (repose
# angle, runout) and what the fill cost (steps, wall time), with the load beside it.
#   usage: bench/fill_ballistic.sh [BUILD_DIR]   env: SEEDS ("1 2 3"), OUT (BUILD/fill-ballistic),
#          OPTS (option file), LIBRARY (build/demo/grains.h5, made by ./scripts/demo), EXTRA
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} seeds=${SEEDS:-1 2 3} out=${OUT:-$b/fill-ballistic}
opts=${OPTS:-share/options/collapse/reduced-lump.opts} lib=${LIBRARY:-build/demo/grains.h5}
[ -f "$lib" ] || { echo "no library $lib: run ./scripts/demo first (or give LIBRARY)" >&2; exit 2; }
mkdir -p "$out"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for k in $seeds; do
  for f in 0 1; do
    n="$out/s$k-b$f"
    [ -f "$n.json" ] && continue
    rm -f "$n-packing.h5"*
    # shellcheck disable=SC2086
    nice "$b/bin/ex5" -options_file "$opts" -shape_library "$lib" -generator_seed "$k" -collapse_fill_ballistic "$f" \
      -collapse_packing "$n-packing.h5" -output_file "$n.h5" -summary "$n.json.part" ${EXTRA:-} > "$n.log" 2>&1 && mv "$n.json.part" "$n.json" &
  done
  wait
  rm -f "$out"/s"$k"-b?-packing.h5 "$out"/s"$k"-b?.h5 "$out"/s"$k"-b?.xmf
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" $seeds <<'PY'
import json, statistics as st, sys
out, seeds = sys.argv[1], sys.argv[2:]
keys = [("n_initial", "grains", "{:.0f}"), ("initial_height", "H_i (m)", "{:.4f}"), ("solid_fraction", "solid fr.", "{:.3f}"),
        ("fab_z", "fabric zz", "{:.3f}"), ("repose_angle", "angle (deg)", "{:.1f}"), ("runout_ratio", "dL/L_i", "{:.2f}"),
        ("fill_steps", "fill steps", "{:.0f}"), ("fill_wall", "fill wall (s)", "{:.1f}"), ("wall_seconds", "run wall (s)", "{:.1f}")]
rows = {0: [], 1: []}
for k in seeds:
    for f in (0, 1):
        s = json.load(open(f"{out}/s{k}-b{f}.json"))
        s["fab_z"] = s.get("fabric_initial", [0, 0, 0])[2]
        s["fill_steps"], s["fill_wall"] = s["phases"]["fill"]["steps"], s["phases"]["fill"]["wall_seconds"]
        rows[f].append(s)
print("| fill | seed | " + " | ".join(k[1] for k in keys) + " |")
print("|---|---|" + "---|" * len(keys))
for f in (0, 1):
    for k, s in zip(seeds, rows[f]):
        print(f"| {'ballistic' if f else 'step by step'} | {k} | " + " | ".join(fmt.format(s[key]) for key, _, fmt in keys) + " |")
for f in (0, 1):
    cells = []
    for key, _, fmt in keys:
        v = [s[key] for s in rows[f]]
        cells.append(fmt.format(st.mean(v)) + (" ± " + fmt.format(st.stdev(v)) if len(v) > 1 else ""))
    print(f"| {'ballistic' if f else 'step by step'} | mean ± sd | " + " | ".join(cells) + " |")
PY
