"""Drivers configure objects, not the options database: the tutorials' scene defaults are set
on the objects they make (create, set, set from options), so any shape and law run in ex3,
options override the defaults, and Sim takes several walls and materials by prefix.

  check_drivers.py BINDIR
  - ex3 -contact_type feng -options_left_error runs (no Hertz option was injected);
  - ex3 -shape_type ls -contact_mu 0.7 deposits level-set grains and says "grains";
  - the default run length (0.3 s) applies only without -steps / -t_final;
  - -walls: a second wall (a plane floor below the box's open bottom) holds the grains;
  - -materials: a grain of a material three times as dense has three times the mass and a
    linear contact sqrt(3) times as long (ex2), and the default material is untouched;
  - bad names (-shape_material, -walls) are errors that name the option and what is valid.
"""
import csv
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import check, close, finish, run, summary  # noqa: E402

B = sys.argv[1]
ex2, ex3 = os.path.join(B, "ex2"), os.path.join(B, "ex3")

# Any law: only the chosen law's options are read, and none is left unused.
s = summary(ex3, ["-contact_type", "feng", "-n_particles", 40, "-steps", 300])
check("ex3 feng with -options_left_error", s["n_particles"] == 40 and s["steps"] == 300)

# Any shape: level-set grains in the default box, with the default Hertz law.
rc, out = run(ex3, ["-shape_type", "ls", "-shape_ls_nodes", 200, "-contact_mu", 0.7, "-n_particles", 30, "-steps", 2000, "-options_left_error"])
check("ex3 -shape_type ls runs and says grains", rc == 0 and "deposited 30 grains" in out and "spheres" not in out.split("deposited")[-1], out.strip().splitlines()[-1])

# Default run length only without -steps / -t_final; -dt overrides the default step.
s = summary(ex3, ["-n_particles", 20, "-dt", "5e-5"])
check("default t_final 0.3 s at -dt 5e-5: 6,000 steps", s["steps"] == 6000, f"steps {s['steps']}")
s = summary(ex3, ["-n_particles", 20, "-dt", "5e-5", "-steps", 8000])
check("-steps alone is not cut at the default 0.3 s", s["steps"] == 8000, f"steps {s['steps']}")

# Several walls: the box without its floor, and a plane floor 10 mm lower named by -walls.
with tempfile.TemporaryDirectory() as d:
    fs = os.path.join(d, "final.csv")
    s = summary(ex3, ["-n_particles", 50, "-t_final", 0.15, "-wall_box_open", "zmin", "-walls", "floor", "-floor_wall_type", "plane",
                      "-floor_wall_plane_point", "0,0,-0.01", "-floor_wall_plane_normal", "0,0,1", "-domain_lo", "-0.01,-0.01,-0.02",
                      "-domain_hi", "0.11,0.11,0.1", "-final_state", fs])
    with open(fs) as f:
        zs = [float(r["z"]) for r in csv.DictReader(f)]
    check("-walls: every grain rests on the lower floor", s["removed"] == 0 and len(zs) == 50 and abs(min(zs) - (-0.01 + 0.002)) < 1e-4 and max(zs) < 0.0,
          f"z {min(zs):.5f} .. {max(zs):.5f} m (floor -0.01 m, r 2 mm)")

# Several materials: a linear impact on a wall lasts pi sqrt(m / kn); three times the density,
# sqrt(3) times as long; the default material stays the default.
base = ["-impact_target", "wall", "-contact_type", "linear", "-contact_kn", "1e4", "-contact_damping_ratio", 0, "-material_density", 2500,
        "-shape_sphere_radius", 0.005, "-impact_speed", 0.1]
a = summary(ex2, base)
b = summary(ex2, base + ["-materials", "heavy,light", "-heavy_material_density", 7500, "-light_material_density", 100, "-shape_material", "heavy"])
c = summary(ex2, base + ["-materials", "heavy", "-heavy_material_density", 7500])
close("heavy material: 3x the mass", b["mass"] / a["mass"], 3.0, rtol=1e-12)
close("heavy material: contact sqrt(3)x as long", b["contact_duration"] / a["contact_duration"], math.sqrt(3), rtol=0.02)
close("heavy material: duration pi sqrt(m/kn)", b["contact_duration"], math.pi * math.sqrt(b["mass"] / 1e4), rtol=0.02)
close("a material named but not taken changes nothing", c["contact_duration"], a["contact_duration"], rtol=1e-12)

# Bad names.
rc, out = run(ex2, base + ["-shape_material", "steel"], check=False)
check("unknown -shape_material is an error naming it", rc != 0 and "steel" in out and "-materials" in out, next((l for l in out.splitlines() if "steel" in l), ""))
rc, out = run(ex3, ["-n_particles", 5, "-steps", 5, "-walls", "lid"], check=False)
check("-walls without its -lid_wall_type is an error naming it", rc != 0 and "-lid_wall_type" in out, next((l for l in out.splitlines() if "lid_wall_type" in l), ""))

finish()
