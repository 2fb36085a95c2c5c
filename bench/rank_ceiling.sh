#!/usr/bin/env bash
# What two ranks can give on this machine: times STEPS steps of a settled bed
# (bench/bed_bench.sh builds it) on 1 rank, on 2 ranks, and as two independent
# 1-rank copies run at the same time. The copies share nothing but the machine
# (caches, memory bandwidth, the host's scheduling of the virtual cores), so
# 2 x t(1 rank) / t(copy) is the most any 2-rank run can reach here; the 2-rank
# speed-up is printed against it. Run it on a quiet machine.
# Usage: bench/rank_ceiling.sh [build-dir]   env: GRAINS (2500), NODES (6000), BOX_Z (0.5), STEPS (400), REPS (2)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build}
n=${GRAINS:-2500} nodes=${NODES:-6000} boxz=${BOX_Z:-0.5} steps=${STEPS:-400} reps=${REPS:-2}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
bed="$b/bench-bed/bed_${n}_ls_${nodes}.h5"
[ -f "$bed" ] || { echo "no bed $bed: run GRAINS=$n NODES=$nodes BOX_Z=$boxz SETTLE=0.6 MODES=on RANKS=1 bench/bed_bench.sh $b first" >&2; exit 1; }
scene=(-shape_type ls -shape_ls_from ellipsoid -shape_ls_axes 0.005,0.004,0.0035 -shape_ls_nodes "$nodes" -contact_type feng -contact_kn 2e5 -contact_kt 1e5
       -contact_mu 0.7 -contact_damping_ratio 0.3 -material_density 2780 -dt 1e-5 -n_particles "$n" -wall_box_hi 0.1,0.08,"$boxz"
       -generator_hi 0.1,0.08,"$(/usr/bin/python3 -c "print($boxz - 0.01)")" -dt_quiet -restart "$bed" -t_final 100 -steps "$steps")
w=$(mktemp -d); trap 'rm -rf "$w"' EXIT
secs() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$1"; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "command: GRAINS=$n NODES=$nodes BOX_Z=$boxz STEPS=$steps REPS=$reps bench/rank_ceiling.sh $b"
best1=1e9 best2=1e9 bestc=1e9
for k in $(seq "$reps"); do
  "$b/bin/ex3" "${scene[@]}" -summary "$w/one.json" > /dev/null ||
    { echo "ex3 failed on $bed; if it was written by another build, GRAINS=$n NODES=$nodes BOX_Z=$boxz SETTLE=0.6 MODES=on RANKS=1 bench/bed_bench.sh $b builds it again" >&2; exit 1; }
  mpiexec -n 2 "$b/bin/ex3" "${scene[@]}" -summary "$w/two.json" > /dev/null
  "$b/bin/ex3" "${scene[@]}" -summary "$w/c1.json" > /dev/null & "$b/bin/ex3" "${scene[@]}" -summary "$w/c2.json" > /dev/null & wait
  t1=$(secs "$w/one.json") t2=$(secs "$w/two.json") tc=$(/usr/bin/python3 -c "print(max($(secs "$w/c1.json"), $(secs "$w/c2.json")))")
  echo "rep $k: 1 rank $t1 s, 2 ranks $t2 s, two 1-rank copies at once $tc s (slower of the two)"
  best1=$(/usr/bin/python3 -c "print(min($best1, $t1))") best2=$(/usr/bin/python3 -c "print(min($best2, $t2))") bestc=$(/usr/bin/python3 -c "print(min($bestc, $tc))")
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 -c "
t1, t2, tc = $best1, $best2, $bestc
print(f'fastest of {$reps}: 2 ranks {t1 / t2:.2f}x one rank; two copies at once run {tc / t1:.2f}x slower each, so 2 ranks can give at most {2 * t1 / tc:.2f}x here; the 2-rank run reaches {t1 / t2 / (2 * t1 / tc):.0%} of that')"
