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


def max_x(path):
    with open(path) as f:
        return max(float(r["x"]) for r in csv.DictReader(f))


with tempfile.TemporaryDirectory() as d:
    a, b = os.path.join(d, "a.csv"), os.path.join(d, "b.csv")
    run(exe, base + ["-steps", 15000, "-final_state", a, "-wall_box_remove_face", "xmax", "-wall_box_remove_time", 0.2])
    run(exe, base + ["-steps", 15000, "-final_state", b, "-wall_box_remove_face", "xmax", "-wall_box_remove_time", 0.05])
    xa, xb = max_x(a), max_x(b)
    check("face still there: particles stay inside x <= 0.1 m", xa <= 0.1, f"max x {xa:.4f}")
    check("face removed at 0.05 s: particles run out past x = 0.1 m", xb > 0.1 + 0.002, f"max x {xb:.4f}")
finish()
