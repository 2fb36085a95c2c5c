#!/usr/bin/env bash
# Where the narrow phase's time goes, per kind of pair side: a throwaway build of the
# checked-out commit with bench/narrow_probe.patch applied (the CPU's time-stamp
# counter read around each pair side of IntrudeKernel, and counters of the scans and
# remakes; x86 only, never part of a normal build). Prints, per kind (fast: every
# listed node still clear; scan0/scanR: a list scanned, without/with records;
# expired, new, shrink: a list remade), the count and the cycles per side, then the
# mean list scan (one SCAN line per evaluator kind that scanned: walls, LS) and list remake.
# Usage: bench/narrow_probe.sh discharge STATE.h5 discharge.spheres [NSTEPS]   (STATE from bench_ls_discharge -save)
#        bench/narrow_probe.sh pass [NODES]                                     (bench_ls -mode pass at 1 m/s, 20 rad/s)
set -euo pipefail
cd "$(dirname "$0")/.."
w=$(mktemp -d)
trap 'git worktree remove --force "$w/src" > /dev/null 2>&1 || true; rm -rf "$w"' EXIT
git worktree add --detach "$w/src" HEAD > /dev/null 2>&1
git -C "$w/src" apply "$PWD/bench/narrow_probe.patch"
cmake -S "$w/src" -B "$w/build" -DCMAKE_BUILD_TYPE=Release > "$w/cmake.log"
cmake --build "$w/build" -j"$(nproc)" --target bench_ls_discharge bench_ls > "$w/build.log" 2>&1 || { tail -20 "$w/build.log" >&2; exit 1; }
case "${1:-}" in
  discharge) "$w/build/bin/bench_ls_discharge" -restart "$2" -positions "$3" -nsteps "${4:-1000}" -chunk "${4:-1000}" 2>&1 | grep -E "REEF_LS_BENCH part|PROBE|SCAN|BUILD" ;;
  pass) "$w/build/bin/bench_ls" -mode pass -overlap -0.03 -orientations 8 -speed 1 -spin 20 -pass_nodes "${2:-2000}" 2>&1 | grep -E "^\| [0-9]|PROBE|SCAN|BUILD" ;;
  *) echo "usage: $0 discharge STATE.h5 discharge.spheres [NSTEPS] | pass [NODES]" >&2; exit 2 ;;
esac
