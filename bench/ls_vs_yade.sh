#!/usr/bin/env bash
# Side by side: YADE's level-set discharge example (timed variant built by
# /work/shared/peers/yade-ls-discharge.sh from the installed yade package) and
# the same scene in ReefDEM (bench/bench_ls_discharge.cpp): 1,000 superellipsoids
# of YADE's 5 shapes, 2,000 nodes each, 20 cells across, kn 1e5, kt 7e4 N/m,
# 25 deg friction, local damping 0.3, dt 25 us. Both report ms per step every CHUNK
# steps; the ratio is printed per chunk. ReefDEM starts from the cloud YADE
# saved (discharge.spheres) with YADE's orientations.
# Usage: NSTEPS=16000 CHUNK=4000 bench/ls_vs_yade.sh [build-dir]   (needs: apt-get install -y yade)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
NSTEPS=${NSTEPS:-16000}
CHUNK=${CHUNK:-4000}
out="$b/bench-ls"
mkdir -p "$out"
peer=${YADE_SCRIPT:-/work/shared/peers/yade-ls-discharge.sh}
command -v yade > /dev/null || { echo "yade is not installed: apt-get install -y yade" >&2; exit 1; }
w=$(mktemp -d)
echo "== YADE $(dpkg-query -W -f='${Version}' yade) (-j2)"
WORK="$w" NSTEPS=$NSTEPS CHUNK=$CHUNK bash "$peer" 2>&1 | tee "$out/yade.log" | grep YADE_LS_BENCH
echo "== ReefDEM (one rank)"
"$b/bin/bench_ls_discharge" -nsteps "$NSTEPS" -chunk "$CHUNK" -positions "$w/discharge.spheres" 2>&1 | tee "$out/reef.log" | grep REEF_LS_BENCH
/usr/bin/python3 - "$out/yade.log" "$out/reef.log" <<'PY'
import re, sys
def rows(path, tag):
    r = {}
    for line in open(path):
        if line.startswith(tag):
            kv = dict(re.findall(r"(\w+)=([\d.eE+-]+)", line))
            if "step" in kv:
                r[int(kv["step"])] = (float(kv["ms_per_step"]), int(kv["contacts"]))
    return r
y, m = rows(sys.argv[1], "YADE_LS_BENCH"), rows(sys.argv[2], "REEF_LS_BENCH")
print("| step | YADE ms/step | YADE contacts | ReefDEM ms/step | ReefDEM contacts | YADE / ReefDEM |")
print("|---|---|---|---|---|---|")
ty = tm = 0
for s in sorted(set(y) & set(m)):
    print(f"| {s} | {y[s][0]:.3f} | {y[s][1]} | {m[s][0]:.3f} | {m[s][1]} | {y[s][0] / m[s][0]:.1f} |")
    ty += y[s][0]; tm += m[s][0]
if tm > 0:
    print(f"mean over the run: YADE {ty:.3f} / ReefDEM {tm:.3f} = {ty / tm:.1f}x")
PY
rm -rf "$w"
