#!/usr/bin/env bash
# Run time against error for the scene a user runs (docs/benchmarks.md "Scene level"): the
# reduced lump column's repose angle, runout and final grains at each LS node count, collapsed
# from ONE packing made at the finest count (the node count does not change a template's grid,
# volume or bounding radius, so the same grains sit in the same places: -restart_allow shapes),
# with dt/2 and sleeping beside the option file's count, against the finest as reference; the
# scatter between packings (SCATTER seeds, each its own packing at the option file's count)
# is the band an error must leave to matter. Writes OUT/table.md and
# docs/figures/time_vs_error_collapse.png (FIG), prints both with the machine and the load.
#   usage: bench/resolution.sh [BUILD_DIR]
#   env: NODES ("6000 2000 1000 500 100", the first is the reference and makes the packing),
#        SEED (1: the packing), SCATTER ("1 2 3"), OUT (BUILD/resolution), BASE (reduced-lump.opts),
#        LIBRARY (build/demo/grains.h5), FIG, EXTRA (more ex5 options for every run), JOBS (2
#        runs at a time; 1 to time them on a quiet machine, one after the other)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} seed=${SEED:-1} scatter=${SCATTER:-1 2 3}
read -r -a nodes <<< "${NODES:-6000 2000 1000 500 100}"
out=${OUT:-$b/resolution} base=${BASE:-share/options/collapse/reduced-lump.opts} lib=${LIBRARY:-build/demo/grains.h5}
fig=${FIG:-docs/figures/time_vs_error_collapse.png}
[ -f "$lib" ] || { echo "no library $lib: run ./scripts/demo first (or give LIBRARY)" >&2; exit 2; }
mkdir -p "$out"
n_opt=$(awk '$1 == "-shape_ls_nodes" { v = $2 } END { print v }' "$base")
dt_opt=$(awk '$1 == "-dt" { v = $2 } END { print v }' "$base")
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "command: NODES=\"${nodes[*]}\" SEED=$seed SCATTER=\"$scatter\" BASE=$base EXTRA=\"${EXTRA:-}\" JOBS=${JOBS:-2} bench/resolution.sh $b"
run() { # name, then ex5 options: one collapse, its summary, final grains and peak memory
  local n=$1
  shift
  [ -f "$out/$n.json" ] && return 0
  # shellcheck disable=SC2086
  nice /usr/bin/time -f "%M" -o "$out/$n.rss" "$b/bin/ex5" -options_file "$base" -shape_library "$lib" "$@" ${EXTRA:-} \
    -collapse_final_state "$out/$n.csv" -summary "$out/$n.json.part" > "$out/$n.log" 2>&1 ||
    { echo "$n failed: see $out/$n.log" >&2; return 1; }
  mv "$out/$n.json.part" "$out/$n.json"
  echo "$n: $(/usr/bin/python3 -c "import json; s = json.load(open('$out/$n.json')); print(f\"{s['repose_angle']:.1f} deg, dL/L_i {s['runout_ratio']:.2f}, collapse {s['phases']['collapse']['wall_seconds']:.0f} s\")")"
}
pk="$out/packing-n${nodes[0]}-s$seed.h5"
run "nodes-${nodes[0]}" -shape_ls_nodes "${nodes[0]}" -generator_seed "$seed" -collapse_packing "$pk"
# The coarser counts on the same packing (in parallel, two at a time), dt/2 and sleeping at the option file's count.
jobs=()
for n in "${nodes[@]:1}"; do jobs+=("nodes-$n -shape_ls_nodes $n"); done
dt_half=$(/usr/bin/python3 -c "print($dt_opt / 2)")
jobs+=("dthalf-$n_opt -shape_ls_nodes $n_opt -dt $dt_half") # a smaller dt on a reused packing is allowed
jobs+=("sleep-$n_opt -shape_ls_nodes $n_opt -sleep_velocity 0.005 -sleep_force 0.5")
for k in $scatter; do
  # Own packings at the option file's count: the scatter between packings.
  jobs+=("scatter-s$k -shape_ls_nodes $n_opt -generator_seed $k -collapse_packing $out/packing-n$n_opt-s$k.h5")
done
export -f run
export out base lib b EXTRA=${EXTRA:-}
printf '%s\n' "${jobs[@]}" | while read -r name rest; do
  case "$name" in scatter-*) echo "$name $rest" ;; *) echo "$name $rest -generator_seed $seed -collapse_packing $pk -restart_allow shapes" ;; esac
done | xargs -P "${JOBS:-2}" -L 1 bash -c 'run "$@"' _
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$fig" "${nodes[0]}" "$n_opt" "$scatter" "${nodes[@]}" <<'PY'
import csv, json, os, statistics as st, sys
out, fig, nref, nopt, scatter, nodes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5].split(), sys.argv[6:]
def load(n):
    s = json.load(open(f"{out}/{n}.json"))
    s["rss_mb"] = int(open(f"{out}/{n}.rss").read().split()[-1]) / 1024
    with open(f"{out}/{n}.csv") as f:
        s["grains"] = {int(r["gid"]): (float(r["x"]), float(r["y"]), float(r["z"])) for r in csv.DictReader(f)}
    return s
ref = load(f"nodes-{nref}")
rows = [(f"{n} nodes", load(f"nodes-{n}")) for n in nodes] + [(f"{nopt} nodes, dt/2", load(f"dthalf-{nopt}")), (f"{nopt} nodes, sleeping", load(f"sleep-{nopt}"))]
sc = [load(f"scatter-s{k}") for k in scatter]
band_a = st.stdev([s["repose_angle"] for s in sc]) if len(sc) > 1 else 0
band_r = st.stdev([s["runout_ratio"] for s in sc]) if len(sc) > 1 else 0
def disp(s):
    common = [g for g in s["grains"] if g in ref["grains"]]
    d = [sum((a - b) ** 2 for a, b in zip(s["grains"][g], ref["grains"][g])) ** 0.5 for g in common]
    return sum(d) / max(1, len(d)) / ref["mean_diameter"]
print(f"reference: {nref} nodes; scatter between {len(sc)} packings at {nopt} nodes: angle sd {band_a:.2f} deg, dL/L_i sd {band_r:.3f}")
head = "| setting | angle (deg) | Δangle (deg) | ΔL/L_i | Δ(ΔL/L_i) | H_f (m) | mean displacement (d) | lost | collapse steps | collapse wall (s) | collapse CPU (s) | peak memory (MB) |"
lines = [head, "|" + "---|" * 12]
pts = []
for name, s in rows:
    c = s["phases"]["collapse"]
    da, dr = s["repose_angle"] - ref["repose_angle"], s["runout_ratio"] - ref["runout_ratio"]
    lines.append(f"| {name} | {s['repose_angle']:.1f} | {da:+.1f} | {s['runout_ratio']:.2f} | {dr:+.2f} | {s['final_height']:.4f} | {disp(s):.2f} | {s['lost']} | "
                 f"{c['steps']} | {c['wall_seconds']:.0f} | {c['cpu_seconds']:.0f} | {s['rss_mb']:.0f} |")
    pts.append((name, c["cpu_seconds"], abs(da), abs(dr)))
for k, s in zip(scatter, sc):
    c = s["phases"]["collapse"]
    lines.append(f"| own packing, seed {k}, {nopt} nodes | {s['repose_angle']:.1f} | {s['repose_angle'] - ref['repose_angle']:+.1f} | {s['runout_ratio']:.2f} | "
                 f"{s['runout_ratio'] - ref['runout_ratio']:+.2f} | {s['final_height']:.4f} | – | {s['lost']} | {c['steps']} | {c['wall_seconds']:.0f} | {c['cpu_seconds']:.0f} | {s['rss_mb']:.0f} |")
text = "\n".join(lines)
open(f"{out}/table.md", "w").write(text + "\n")
print(text)
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
fig_, ax = plt.subplots(1, 2, figsize=(10, 3.8))
for k, (lab, band) in enumerate((("|Δ repose angle| (deg)", band_a), ("|Δ ΔL/L_i|", band_r))):
    ax[k].axhspan(0, band, color="0.85", label=f"between packings (sd of {len(sc)})")
    for i, (name, t, ea, er) in enumerate(pts):
        ax[k].plot(t, (ea, er)[k], "o", color="C1" if "," in name else "C0")
        # Labels above and below in turn: settings of about the same cost do not overwrite each other.
        ax[k].annotate(name, (t, (ea, er)[k]), fontsize=7, xytext=(4, 4 if i % 2 == 0 else -10), textcoords="offset points")
    ax[k].set_xscale("log")
    ax[k].set_xlabel("CPU time of the collapse (s)")
    ax[k].set_ylabel(lab + f", against {nref} nodes")
    ax[k].legend(fontsize=7, loc="upper right")
fig_.suptitle("Reduced lump column: resolution against the error it makes (one packing; band: scatter between packings)", fontsize=9)
fig_.tight_layout()
os.makedirs(os.path.dirname(os.path.abspath(fig)), exist_ok=True)
fig_.savefig(fig, dpi=120)
print("figure:", fig)
PY
