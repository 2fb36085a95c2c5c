#!/usr/bin/env bash
# Table 1's "damping coefficient" under three readings (docs/collapse.md "Damping"): the contact
# dashpot's damping ratio alone (the option files' reading), Cundall's local damping alone, and
# both at the same value; Table 2's friction cases (R: mu 0.7, 1: mu 0.1, 2: mu 0.3) and case 7
# (damping 0.7) on the reduced lump column over SEEDS packings. Each packing is made once (the
# option files' reading, case R) and every case of every reading collapses that same packing, so
# the readings are compared on the same grains; only the collapse feels the reading. Prints the
# repose angle, runout, H_f and grains lost per case and reading, as mean +- sd over the
# packings, beside the paper's angles, with the machine and the load. Resumable: a case whose
# summary exists is not rerun (scripts/calibrate).
#   usage: bench/damping_readings.sh [BUILD_DIR]
#   env: SEEDS ("1 2 3"), CASES ("R 1 2 7"), READINGS ("ratio local both"), JOBS (2),
#        OUT (BUILD/damping-readings), BASE (reduced-lump.opts), LIBRARY (build/demo/grains.h5),
#        EXTRA (more ex5 options for every run), DT_DAMPED (9e-6 s: the step of the cases that set
#        their own damping, i.e. case 7, under every reading; the demo's CT lumps at ratio 0.7 have
#        a critical step of 3.1e-5 s, of which case 7's 1e-5 s is above -dt_safety 0.3)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build} seeds=${SEEDS:-1 2 3} cases=${CASES:-R 1 2 7} readings=${READINGS:-ratio local both} jobs=${JOBS:-2}
out=${OUT:-$b/damping-readings} base=${BASE:-share/options/collapse/reduced-lump.opts} lib=${LIBRARY:-build/demo/grains.h5}
[ -f "$lib" ] || { echo "no library $lib: run ./scripts/demo first (or give LIBRARY)" >&2; exit 2; }
case " $cases " in *" R "*) ;; *) echo "CASES must hold R (the case that makes each packing)" >&2; exit 2 ;; esac
mkdir -p "$out/cases"
# The base's damping ratio is the coefficient of every case that does not set its own.
c0=$(awk '$1 == "-contact_damping_ratio" { v = $2 } END { print v }' "$base")
[ -n "$c0" ] || { echo "$base sets no -contact_damping_ratio: nothing to read" >&2; exit 2; }
for r in $readings; do
  mkdir -p "$out/cases/$r"
  for c in $cases; do
    f=share/options/collapse/table2/$c.opts
    [ -f "$f" ] || { echo "no case file $f" >&2; exit 2; }
    v=$(awk -v d="$c0" '$1 == "-contact_damping_ratio" { d = $2 } END { print d }' "$f")
    own=$(awk '$1 == "-contact_damping_ratio" { print "yes" }' "$f")
    { grep -v -- '-contact_damping_ratio' "$f" | { if [ -n "$own" ]; then grep -v -- '^-dt '; echo "-dt ${DT_DAMPED:-9e-6}"; else cat; fi; }
      case "$r" in
        ratio) echo "-contact_damping_ratio $v" ;;
        local) echo "-contact_damping_ratio 0"; echo "-integrator_local_damping $v" ;;
        both) echo "-contact_damping_ratio $v"; echo "-integrator_local_damping $v" ;;
        *) echo "READINGS: ratio, local or both, got '$r'" >&2; exit 2 ;;
      esac; } > "$out/cases/$r/$c.opts"
  done
done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "command: SEEDS=\"$seeds\" CASES=\"$cases\" READINGS=\"$readings\" BASE=$base EXTRA=\"${EXTRA:-}\" bench/damping_readings.sh $b"
ordered() { echo "$out/cases/$1/R.opts"; for c in $cases; do [ "$c" = R ] || echo "$out/cases/$1/$c.opts"; done; }
sweep() { # seed reading: one reading's cases over the seed's packing
  local k=$1 r=$2 d="$out/s$1-$2"
  mkdir -p "$d"
  if [ "$r" != ratio ]; then
    [ -f "$d/packing.h5" ] || cp "$out/s$k-ratio/packing.h5" "$d/packing.h5"
  fi
  # shellcheck disable=SC2046,SC2086
  nice /usr/bin/python3 scripts/calibrate --base "$base" --out "$d" --jobs 1 --exe "$b/bin/ex5" $(ordered "$r") -- \
    -shape_library "$lib" -generator_seed "$k" -restart_allow integrator ${EXTRA:-} > "$d.log" 2>&1 ||
    { echo "seed $k reading $r failed: see $d.log" >&2; return 1; }
  rm -f "$d"/*/output.h5 "$d"/*/output.xmf
}
export -f sweep ordered
export out base lib b cases
export EXTRA=${EXTRA:-}
# The option files' reading first: it makes each seed's packing, which the other readings copy.
for k in $seeds; do echo "$k ratio"; done | xargs -P "$jobs" -n 2 bash -c 'sweep "$0" "$1"'
for k in $seeds; do for r in $readings; do [ "$r" = ratio ] || echo "$k $r"; done; done | xargs -P "$jobs" -n 2 bash -c 'sweep "$0" "$1"'
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$seeds" "$cases" "$readings" <<'PY'
import json, os, re, statistics as st, sys
out, seeds, cases, readings = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split()
def paper(c):
    m = re.search(r"paper:\s*(?:repose angle\s*)?([0-9.]+)\s*deg", open(f"share/options/collapse/table2/{c}.opts").read())
    return m.group(1) if m else ""
def ms(v, fmt):
    return fmt.format(st.mean(v)) + (" ± " + fmt.format(st.stdev(v)) if len(v) > 1 else "")
print("| reading | case | paper (deg) | angle per packing (deg) | angle (deg) | ΔL/L_i | H_f (m) | lost | not at rest | collapse wall (s) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for r in readings:
    for c in cases:
        s = [json.load(open(f"{out}/s{k}-{r}/{c}/summary.json")) for k in seeds]
        a = [x["repose_angle"] for x in s]
        print(f"| {r} | {c} | {paper(c)} | {' / '.join(f'{v:.1f}' for v in a)} | {ms(a, '{:.1f}')} | "
              f"{ms([x['runout_ratio'] for x in s], '{:.2f}')} | {ms([x['final_height'] for x in s], '{:.4f}')} | "
              f"{sum(x['lost'] for x in s)} | {sum(1 for x in s if not x.get('at_rest', True))} | "
              f"{ms([x['phases']['collapse']['wall_seconds'] for x in s], '{:.0f}')} |")
PY
