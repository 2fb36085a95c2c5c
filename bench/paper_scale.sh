#!/usr/bin/env bash
# Case R at paper scale, end to end (paper section 5.3, Table 1): a CT-pipeline library of
# lump-like grains with their voids (reef-ctgen -> reef-ct -scheme voids, LS at 200 um and SH
# degree-10 fits of the same grains), then the column collapse of lump-ls.opts (LS, 6,000
# nodes) and of lump-sh.opts (SH, 1,000 nodes) on RANKS ranks, each as a resumable chain:
# ex5 runs with -collapse_wall_limit CHUNK until its summary is complete, so a killed or
# time-limited sitting continues where it stopped (rerun the script: finished cases are kept).
# Prints each phase's wall and CPU time, steps and grains (the summary's "phases") beside the
# paper's 42.1 h (LS) and 18.0 h (SH) on 32 threads, with the machine and the load.
#   usage: bench/paper_scale.sh [BUILD_DIR]   env: RANKS (2), CHUNK (1200 s), CASES ("ls sh"),
#          GRAINS (60 scanned lumps), OUT (BUILD/paper-scale), EXTRA (more ex5 options, e.g.
#          "-collapse_height 0.05 -collapse_length 0.03 -collapse_depth 0.03" for a quick try)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} ranks=${RANKS:-2} chunk=${CHUNK:-1200} cases=${CASES:-ls sh} grains=${GRAINS:-60}
out=${OUT:-$b/paper-scale}; mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
lib="$out/lumps$grains.h5"
if [ ! -f "$lib" ]; then # made in a temporary folder, moved in when complete
  tmp=$(mktemp -d "$out/tmp.XXXXXX"); trap 'rm -rf "$tmp"' EXIT
  t0=$SECONDS
  "$b/bin/reef-ctgen" -output "$tmp/scan" -ctgen_nlump "$grains" -ctgen_nstick 0 -ctgen_dmin 0.007 -ctgen_dmax 0.011 \
    -ctgen_voxel 2.5e-4 -ctgen_noise 0.02 -ctgen_gap 1e-3 -ctgen_seed 1 > "$tmp/ctgen.log"
  "$b/bin/reef-ct" -input "$tmp/scan.json" -scheme voids -ct_ls_spacing 2e-4 -ct_sh_degree 10 -morph_roundness 0 \
    -summary "$tmp/ct.json" -ct_library "$tmp/lib.h5" > "$tmp/ct.log"
  mv "$tmp/lib.h5" "$lib"
  echo "library: $lib, $grains lumps with voids, made in $((SECONDS - t0)) s"
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $ranks ranks; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for c in $cases; do
  case "$c" in
    ls) opts=(-options_file share/options/collapse/lump-ls.opts -shape_library "$lib" -shape_library_as ls -shape_ls_nodes 6000) paper="42.1 h" ;;
    sh) opts=(-options_file share/options/collapse/lump-sh.opts -shape_library "$lib" -shape_library_as sh) paper="18.0 h" ;;
    *) echo "CASES: ls or sh, got '$c'" >&2; exit 2 ;;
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
      f"H_f {s['final_height']:.4f} m, lost {s['lost']}, at rest {s['at_rest']} (paper: {paper} on 32 threads)")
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
