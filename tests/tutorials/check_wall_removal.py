"""A box face removed at a given time lets the particles out (the column
collapse opens one side): before the removal no particle passes the face,
after it particles run out beyond it."""
import csv
import os
import sys
import tempfile

from reeftest import run, check, finish

exe = sys.argv[1]
base = ["-n_particles", 200, "-monitor_interval", 0, "-generator_velocity", "0.5,0,0", "-wall_box_hi", "0.1,0.1,0.1", "-generator_hi", "0.1,0.1,0.1",
        "-domain_lo", "-0.1,-0.1,-0.1", "-domain_hi", "0.5,0.2,0.2", "-domain_remove_outside", "1"]


R = 0.002  # ex3's sphere radius


def max_x(path):
    with open(path) as f:
        return max(float(r["x"]) for r in csv.DictReader(f))


with tempfile.TemporaryDirectory() as d:
    a, b = os.path.join(d, "a.csv"), os.path.join(d, "b.csv")
    run(exe, base + ["-steps", 15000, "-final_state", a, "-wall_box_remove_face", "xmax", "-wall_box_remove_time", 0.2])
    run(exe, base + ["-steps", 15000, "-final_state", b, "-wall_box_remove_face", "xmax", "-wall_box_remove_time", 0.05])
    xa, xb = max_x(a), max_x(b)
    # A sphere touching the face has its centre at 0.1 - R, less the Hertz overlap (below a micron
    # here); 1 % of R of slack allows that, not a grain a radius beyond where it should be.
    check("face still there: every sphere centre within x <= 0.1 m - R", xa <= 0.1 - R + 0.01 * R, f"max x {xa:.6f}, 0.1 - R = {0.1 - R:.6f}")
    check("face still there: grains pushed at 0.5 m/s reach the face", xa >= 0.1 - R - 0.01 * R, f"max x {xa:.6f}")
    check("face removed at 0.05 s: particles run out past x = 0.1 m", xb > 0.1 + 0.002, f"max x {xb:.4f}")
finish()
