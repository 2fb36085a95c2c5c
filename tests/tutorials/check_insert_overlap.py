"""The insert generator's overlap test (-generator_overlap, docs/collapse.md "Fill"): one pack of
elongated LS ellipsoids (semi-axes 3 x 0.9 x 0.75 mm) into a 20 x 20 x 15 mm region, no gravity,
one step (ex3). Checks: with oriented bounding boxes apart the pack holds at least twice the
grains of bounding spheres apart; no two grains overlap (the ellipsoids themselves: 4,000 surface
points of each against every other's analytic inside, a check that finds a planted overlap),
though many pairs sit closer than two bounding radii (the boxes, not the spheres, decided); no
contact and no motion after one step; the default is "sphere" (the same draws as asking for it);
a value that is not sphere or box is refused naming the valid ones.

usage: check_insert_overlap.py EX3
"""
import json
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import check, close, finish, run  # noqa: E402

ex3 = sys.argv[1]
AXES = np.array([0.003, 0.0009, 0.00075])
BASE = ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", ",".join(map(str, AXES)), "-shape_ls_spacing", 0.0002,
        "-shape_ls_nodes", 300, "-material_density", 2780, "-contact_type", "linear", "-contact_kn", 2000, "-contact_mu", 0.5,
        "-dt", 1e-5, "-t_final", 1e-5, "-gravity", "0,0,0", "-generator_type", "insert", "-generator_n", 300,
        "-generator_lo", "0,0,0", "-generator_hi", "0.02,0.02,0.015", "-wall_box_lo", "-0.01,-0.01,-0.01", "-wall_box_hi", "0.03,0.03,0.03",
        "-monitor_interval", 0]


def pack(d, name, extra):
    s, f = os.path.join(d, name + ".json"), os.path.join(d, name + ".csv")
    run(ex3, BASE + extra + ["-summary", s, "-final_state", f])
    return json.load(open(s)), np.genfromtxt(f, delimiter=",", names=True)


def rot(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def overlaps(c, R):
    """Pairs whose ellipsoids overlap: a surface point of one strictly inside the other (1e-9 m margin)."""
    rng = np.random.default_rng(1)
    u = rng.normal(size=(4000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    surf = u * AXES  # body-frame surface points
    bad = []
    for i in range(len(c)):
        pts = surf @ R[i].T + c[i]
        for j in range(len(c)):
            if i == j or np.linalg.norm(c[i] - c[j]) > 2 * AXES[0]:
                continue
            b = (pts - c[j]) @ R[j] / AXES
            if (np.linalg.norm(b, axis=1) < 1 - 1e-9 / AXES[2]).any():
                bad.append((i, j))
    return bad


with tempfile.TemporaryDirectory() as d:
    s_sph, f_sph = pack(d, "sphere", ["-generator_overlap", "sphere"])
    s_def, f_def = pack(d, "default", [])
    s_box, f_box = pack(d, "box", ["-generator_overlap", "box"])
    n_s, n_b = s_sph["n_particles"], s_box["n_particles"]
    check("boxes apart place at least twice the grains of spheres apart", n_b >= 2 * n_s > 0, f"{n_b} against {n_s}")
    check("default = sphere, the same draws", s_def["n_particles"] == n_s and np.array_equal(f_def, f_sph))
    c = np.stack([f_box["x"], f_box["y"], f_box["z"]], axis=1)
    R = [rot(q) for q in np.stack([f_box["qx"], f_box["qy"], f_box["qz"], f_box["qw"]], axis=1)]
    bad = overlaps(c, R)
    check("boxes apart: no two ellipsoids overlap", not bad, str(bad[:5]))
    dist = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=2) + np.eye(len(c))
    close_pairs = int(((dist < 2 * AXES[0]).sum()) // 2)
    check("boxes apart: pairs closer than two bounding radii (the spheres would have refused them)", close_pairs >= n_b // 2, f"{close_pairs} pairs")
    # The overlap check finds an overlap when there is one: move grain 1 onto grain 0, 1 mm off.
    c2 = c.copy()
    c2[1] = c2[0] + np.array([0.001, 0, 0])
    check("the ellipsoid check finds a planted overlap", (0, 1) in overlaps(c2[:2], R[:2]))
    check("boxes apart: no contact after one step", s_box["contacts"] == 0, str(s_box["contacts"]))
    close("boxes apart: no motion after one step (kinetic energy)", s_box["final_kinetic_energy"], 0.0, atol=1e-18)
    ext = np.abs(np.stack(R)) @ AXES  # world half extents of the (exact) ellipsoids' boxes
    check("boxes apart: every grain inside the region", bool(((c - ext >= -1e-4) & (c + ext <= np.array([0.02, 0.02, 0.015]) + 1e-4)).all()))
    rc, out = run(ex3, BASE + ["-generator_overlap", "cube"], check=False)
    ok = rc != 0 and "-generator_overlap" in out and "sphere box" in out
    check("-generator_overlap cube refused, naming the valid values", ok, "" if ok else out[-300:])
finish()
