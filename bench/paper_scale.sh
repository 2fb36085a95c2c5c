#!/usr/bin/env bash
# Case R at paper scale, end to end (paper section 5.3, Table 1), with the paper's grains of
# scripts/paper-grains (made first if missing: CT lumps and sticks with their voids, LS at
# 200 um, SH fits, 2,500 RF-SH grains each): the column collapse of lump-ls.opts (CT lumps
# as LS with voids, 6,000 nodes), lump-sh.opts (RF-SH lumps as SH, 1,000 nodes) and
# stick-ls.opts (CT sticks as LS, 6,000 nodes) on RANKS ranks, each as a resumable chain:
# ex5 runs with -collapse_wall_limit CHUNK until its summary is complete, so a killed or
# time-limited sitting continues where it stopped (rerun the script: finished cases are kept).
# Prints each phase's wall and CPU time, steps and grains (the summary's "phases") beside the
# paper's 42.1 h (LS) and 18.0 h (SH) on 32 threads, with the machine and the load.
#   usage: bench/paper_scale.sh [BUILD_DIR]   env: RANKS (2), CHUNK (1200 s), CASES ("ls sh";
#          also "stick"), GRAINS (build/paper-grains), OUT (BUILD/paper-scale), EXTRA (more ex5
#          options, e.g. "-collapse_height 0.05 -collapse_length 0.03 -collapse_depth 0.03")
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} ranks=${RANKS:-2} chunk=${CHUNK:-1200} cases=${CASES:-ls sh} grains=${GRAINS:-build/paper-grains}
out=${OUT:-$b/paper-scale}; mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for f in lumps.h5 lumps-rfsh.h5 sticks.h5; do
  [ -f "$grains/$f" ] || { BIN=$b/bin scripts/paper-grains "$grains"; break; }
done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $ranks ranks; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for c in $cases; do
  case "$c" in
    ls) opts=(-options_file share/options/collapse/lump-ls.opts -shape_library "$grains/lumps.h5") paper="42.1 h; 29.6 deg, laboratory 30.3" ;;
    sh) opts=(-options_file share/options/collapse/lump-sh.opts -shape_library "$grains/lumps-rfsh.h5") paper="18.0 h; 30.1 deg, laboratory 30.3" ;;
    stick) opts=(-options_file share/options/collapse/stick-ls.opts -shape_library "$grains/sticks.h5") paper="laboratory 35.2 deg" ;;
    *) echo "CASES: ls, sh or stick, got '$c'" >&2; exit 2 ;;
  esac
  s="$out/$c.json" k=0
  # shellcheck disable=SC2086
  while [ ! -f "$s" ] || ! /usr/bin/python3 -c "import json,sys; sys.exit(0 if json.load(open('$s')).get('complete', True) is not False else 1)"; do
    k=$((k + 1))
    mpiexec -n "$ranks" "$b/bin/ex5" "${opts[@]}" -collapse_packing "$out/$c-packing.h5" -collapse_wall_limit "$chunk" -monitor_interval 0 \
      -collapse_profile "$out/$c-profile.csv" -collapse_speed "$out/$c-speed.csv" -output_file "$out/$c.h5" -summary "$s" ${EXTRA:-} > "$out/$c-run$k.log" 2>&1 ||
      { echo "$c: ex5 failed, see $out/$c-run$k.log" >&2; exit 1; }
    echo "$c: sitting $k: $(grep -E '^(fill|collapse): ' "$out/$c-run$k.log" | tail -1)"
  done
  /usr/bin/python3 - "$s" "$c" "$paper" <<'EOF'
import json, sys
s, name, paper = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
print(f"{name}: {s['n_initial']} grains, repose angle {s['repose_angle']:.1f} deg (R^2 {s['repose_fit_r2']:.3f}), dL/L_i {s['runout_ratio']:.2f}, "
      f"H_f {s['final_height']:.4f} m, lost {s['lost']}, at rest {s['at_rest']} (paper: {paper})")
print(f"{'phase':9s} {'wall (s)':>10s} {'CPU (s)':>10s} {'steps':>9s} {'grains':>7s}")
tot = [0.0, 0.0, 0]
for p in ("setup", "fill", "relax", "collapse"):
    c = s["phases"][p]
    tot = [tot[0] + c["wall_seconds"], tot[1] + c["cpu_seconds"], tot[2] + c["steps"]]
    print(f"{p:9s} {c['wall_seconds']:10.1f} {c['cpu_seconds']:10.1f} {c['steps']:9d} {c['grains']:7d}")
print(f"{'total':9s} {tot[0]:10.1f} {tot[1]:10.1f} {tot[2]:9d}   ({tot[0] / 60:.1f} min of wall time)")
EOF
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
