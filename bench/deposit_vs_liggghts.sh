#!/usr/bin/env bash
# Sphere deposition, ReefDEM (ex3) against LIGGGHTS on the same scene, run
# side by side on this machine; prints the cost per particle-step of each and
# their ratio. The scene: d = 4 mm spheres on a simple-cubic lattice of
# spacing 4.4 mm (22 x 22 per layer) dropped into a 0.1 x 0.1 m box; Hertz
# with tangential history, mu = 0.5, e = 0.5, E = 1e7 Pa, nu = 0.3,
# rho = 2500 kg/m^3, dt = 1e-5 s, skin 0.8 mm.
#
# Usage: bench/deposit_vs_liggghts.sh [BUILD_DIR]
#   LAYERS="2 21" RANKS="1 2" STEPS=40000 bench/deposit_vs_liggghts.sh build
# LAYERS=2 gives 968 spheres, 21 gives 10,164 (the peer scene), 207 gives 100,188.
set -euo pipefail
build=${1:-build}
LAYERS=${LAYERS:-"2 21"}
RANKS=${RANKS:-"1 2"}
STEPS=${STEPS:-40000}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
command -v liggghts >/dev/null || { echo "liggghts not found: apt-get install liggghts" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1 /proc/loadavg)"
echo "# steps: $STEPS"
printf "%-8s %-6s %-16s %-16s %-8s\n" particles ranks reefdem_ns liggghts_ns ratio
for L in $LAYERS; do
  ztop=$(awk -v l="$L" 'BEGIN{printf "%.6f", 0.01 + l * 0.0044}')
  zbox=$(awk -v z="$ztop" 'BEGIN{printf "%.6f", z + 0.05}')
  cat > "$work/in.deposit" <<IN
atom_style granular
atom_modify map array
boundary  f f f
newton    off
communicate single vel yes
units     si
region    box block 0 0.1 0 0.1 0 $zbox units box
create_box 1 box
neighbor  0.0008 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-5
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix zwalls1 all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix xwalls1 all wall/gran model hertz tangential history primitive type 1 xplane 0.0
fix xwalls2 all wall/gran model hertz tangential history primitive type 1 xplane 0.1
fix ywalls1 all wall/gran model hertz tangential history primitive type 1 yplane 0.0
fix ywalls2 all wall/gran model hertz tangential history primitive type 1 yplane 0.1
lattice   sc 0.0044
region    fill block 0.003 0.097 0.003 0.097 0.01 $ztop units box
create_atoms 1 region fill
set       group all diameter 0.004 density 2500
fix integr all nve/sphere
thermo    100000
thermo_modify lost ignore norm no
run       $STEPS
IN
  n=$((484 * L))
  for P in $RANKS; do
    launch=(); [ "$P" -gt 1 ] && launch=(mpiexec -n "$P")
    ( cd "$work" && "${launch[@]}" liggghts -in in.deposit -log none > lig.out 2>&1 )
    lt=$(grep -m1 "Loop time of" "$work/lig.out" | awk '{print $4}')
    na=$(grep -m1 "Loop time of" "$work/lig.out" | awk '{print $12}')
    "${launch[@]}" "$build/bin/ex3" -n_particles "$n" -shape_sphere_radius 0.002 -material_density 2500 -contact_type hertz \
      -contact_E 1e7 -contact_nu 0.3 -contact_mu 0.5 -contact_restitution 0.5 -dt 1e-5 -steps "$STEPS" -skin 0.0008 \
      -generator_type lattice -generator_spacing 0.0044 -generator_jitter 0 -generator_random_orientation 0 \
      -generator_lo 0.001,0.001,0.008 -generator_hi 0.1,0.1,"$ztop" -wall_type box -wall_box_lo 0,0,0 -wall_box_hi 0.1,0.1,"$zbox" \
      -wall_box_open zmax -domain_lo -0.01,-0.01,-0.01 -domain_hi 0.11,0.11,"$zbox" -monitor_interval 0 -summary "$work/s.json" > "$work/reef.out"
    rt=$(/usr/bin/python3 -c "import json;print(json.load(open('$work/s.json'))['wall_seconds'])")
    rn=$(/usr/bin/python3 -c "import json;print(json.load(open('$work/s.json'))['n_particles'])")
    [ "$rn" = "$na" ] || echo "# warning: particle counts differ (ReefDEM $rn, LIGGGHTS $na)"
    awk -v n="$n" -v p="$P" -v rt="$rt" -v lt="$lt" -v s="$STEPS" 'BEGIN{r=rt/(n*s)*1e9; l=lt/(n*s)*1e9; printf "%-8d %-6d %-16.1f %-16.1f %-8.2f\n", n, p, r, l, r/l}'
  done
done
