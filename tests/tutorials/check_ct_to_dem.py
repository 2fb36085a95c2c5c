"""CT particles run in the DEM: ex4 writes a shape library from a synthetic
scan, and ex1 loads one of its level-set entries (-shape_ls_from file
-shape_ls_file LIB.h5:/GROUP). The level set keeps the volumes the CT
pipeline measured (solid and void-filled) and gives a contact that works."""
import csv
import json
import os
import re
import sys
import tempfile

from reeftest import run, close, check, finish

ex4, ex1, opts = sys.argv[1], sys.argv[2], sys.argv[3]
with tempfile.TemporaryDirectory() as d:
    run(ex4, ["-options_file", opts, "-ex4_dir", d, "-summary", os.path.join(d, "s.json")])
    particles = json.load(open(os.path.join(d, "s.json"))).get("particles", [])
    check("ex4 found particles", len(particles) > 0, f"({len(particles)} in its summary)")
    if not particles:
        finish()
    ct = particles[0]
    lib = os.path.join(d, "shapes.h5")
    grp = f"/p{ct['label']:04d}/ls_100um"  # the scan resolution
    _, out = run(ex1, ["-shape_type", "ls", "-shape_ls_from", "file", "-shape_ls_file", f"{lib}:{grp}", "-shape_view", "-shape_ls_nodes", 2000,
                       "-contact_type", "feng", "-contact_kn", 1e4, "-push_target", "wall", "-push_speed", 0.01, "-summary", os.path.join(d, "e1.json"),
                       "-csv", os.path.join(d, "f.csv")])
    m = re.search(r"volume ([0-9.eE+-]+) m\^3 \(apparent ([0-9.eE+-]+)\)", out)
    check("shape view reports the volumes", m is not None, "" if m else "(no 'volume ... (apparent ...)' line in the output of -shape_view; its tail:\n" + out[-500:] + ")")
    if m:
        close("LS solid volume = CT solid volume", float(m.group(1)), ct["solid_volume"], rtol=0.02)
        close("LS void-filled volume = CT apparent volume", float(m.group(2)), ct["apparent_volume"], rtol=0.02)
    e1 = json.load(open(os.path.join(d, "e1.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "f.csv"))))
    fo = [float(r["force_N"]) for r in rows]
    check("force recorded", len(fo) >= 2, f"({len(fo)} rows in f.csv)")
    fmax = max(fo, default=0.0)
    # Pushed slowly into a wall, the grain's contact is elastic and the intruding part only grows:
    # the force starts from zero at first touch (no grain placed inside the wall), rises with the
    # overlap (no node lost or double counted; 0.1 % of the peak for the momentum the grain carries).
    if len(fo) >= 2:
        check("force starts from zero at first contact", fmax > 0 and fo[0] < 0.02 * fmax, f"(first {fo[0]:.3g} N, peak {fmax:.3g} N)")
        drops = max(a - b for a, b in zip(fo, fo[1:]))
        check("force rises with the overlap", drops <= 1e-3 * fmax, f"(largest drop {drops:.3g} N)")
    check("force-overlap nearly linear (slope = fitted stiffness)", e1.get("r2", 0) > 0.95, str(e1))
finish()
