"""Grains a viewer can draw: a deposition of level-set ellipsoids writes each
template's surface mesh once (/shapes/template_NNN, body frame) and, per
snapshot, every grain's surface placed by its position and orientation
(/snapshot_N/surface), listed by the .xmf as a triangle grid. Checked here
with h5py alone (no viewer needed): the template mesh is closed and
consistently oriented, its vertices lie on the ellipsoid, it encloses the
ellipsoid's volume; each grain's block of vertices is x + R(q) v of the
template's vertices for that grain's stored position and quaternion; the
counts the .xmf gives match the datasets; a restart appends surfaces."""
import os
import re
import sys
import tempfile

import h5py
import numpy as np

from reeftest import run, check, close, finish

exe = sys.argv[1]
a, b, c = 0.003, 0.002, 0.0015
common = ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", f"{a},{b},{c}", "-shape_ls_nodes", 200,
          "-contact_type", "feng", "-contact_kn", "2e4", "-n_particles", 12, "-dt", "1e-5", "-generator_random_orientation",
          "-output_fields", "gid", "-monitor_interval", 0]


def quat_matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def closed_and_oriented(tri):
    """Every directed edge once, and its reverse once: a closed, consistently oriented surface."""
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    directed = set(map(tuple, e))
    return len(directed) == len(e) and all((j, i) in directed for i, j in directed)


def volume(x, tri):
    p0, p1, p2 = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    return np.einsum("ij,ij->i", p0, np.cross(p1, p2)).sum() / 6.0


with tempfile.TemporaryDirectory() as d:
    h5, ck = os.path.join(d, "dep.h5"), os.path.join(d, "ck.h5")
    run(exe, common + ["-steps", 400, "-output_interval", 200, "-output_file", h5, "-checkpoint", ck])
    with h5py.File(h5, "r") as f:
        check("one template mesh stored", list(f["shapes"].keys()) == ["template_000"], str(list(f["shapes"].keys())))
        tv = f["shapes/template_000/vertices"][...]
        tt = f["shapes/template_000/triangles"][...].astype(np.int64)
        check("template mesh has vertices and triangles", len(tv) > 100 and len(tt) > 100, f"({len(tv)} vertices, {len(tt)} triangles)")
        check("template mesh closed and consistently oriented", closed_and_oriented(tt))
        check("every template vertex is used", len(np.unique(tt)) == len(tv))
        q = np.sqrt((tv[:, 0] / a) ** 2 + (tv[:, 1] / b) ** 2 + (tv[:, 2] / c) ** 2)
        # The ellipsoid's axes are its principal axes, so the body frame is the ellipsoid's own.
        close("template vertices on the ellipsoid: max |r/r_surface - 1|", float(np.abs(q - 1).max()), 0.0, atol=0.06)
        close("template mesh volume / (4/3 pi a b c)", volume(tv, tt) / (4 / 3 * np.pi * a * b * c), 1.0, rtol=0.05)
        snaps = sorted(k for k in f.keys() if k.startswith("snapshot_"))
        check("snapshots at steps 0, 200, 400", snaps == ["snapshot_000000", "snapshot_000200", "snapshot_000400"], str(snaps))
        for s in snaps:
            g = f[s]
            pos, quat, gid = g["position"][...], g["quaternion"][...], g["gid"][...].astype(np.int64)
            sv = g["surface/vertices"][...].astype(np.float64)
            st = g["surface/triangles"][...]
            sg = g["surface/gid"][...]
            n = len(pos)
            check(f"{s}: vertices = grains x template vertices", len(sv) == n * len(tv), f"({len(sv)} = {n} x {len(tv)})")
            check(f"{s}: triangles = grains x template triangles", len(st) == n * len(tt))
            order = np.argsort(gid)  # surfaces are stored in gid order
            err = 0.0
            for k, i in enumerate(order):
                want = pos[i] + tv @ quat_matrix(quat[i]).T
                err = max(err, float(np.abs(sv[k * len(tv):(k + 1) * len(tv)] - want).max()))
                blk = st[k * len(tt):(k + 1) * len(tt)] - k * len(tv)
                if not np.array_equal(blk, tt) or not np.all(sg[k * len(tt):(k + 1) * len(tt)] == gid[i]):
                    err = 1.0
            close(f"{s}: grain vertices at x + R(q) v (max error, m)", err, 0.0, atol=2e-8)
        turned = max(abs(abs(q4[3]) - 1) for q4 in f[snaps[-1]]["quaternion"][...])
        check("grains are turned (the transform is exercised)", turned > 0.05, f"(max 1 - |w| = {turned:.3f})")
    xmf = open(h5[:-3] + ".xmf").read()
    grids = re.findall(r'<Grid Name="(snapshot_\d+)_surface".*?NumberOfElements="(\d+)".*?Dimensions="(\d+) 3" NumberType="Float" Precision="4"', xmf, re.S)
    check("the .xmf lists a surface grid per snapshot", [g[0] for g in grids] == snaps, str([g[0] for g in grids]))
    check("the .xmf counts match the datasets", all(int(g[1]) == 12 * len(tt) and int(g[2]) == 12 * len(tv) for g in grids))
    # A restart appends snapshots with their surfaces; /shapes is kept.
    run(exe, common + ["-steps", 200, "-output_interval", 200, "-output_file", h5, "-restart", ck])
    with h5py.File(h5, "r") as f:
        snaps2 = sorted(k for k in f.keys() if k.startswith("snapshot_"))
        check("restart appends a snapshot with surfaces", snaps2[-1] == "snapshot_000600" and "surface" in f["snapshot_000600"], str(snaps2))
    xmf = open(h5[:-3] + ".xmf").read()
    check("the .xmf lists the appended surfaces", "snapshot_000600_surface" in xmf and "snapshot_000000_surface" in xmf)
    # Spheres: no surfaces (a sphere is drawn from its position and radius).
    hs = os.path.join(d, "spheres.h5")
    run(exe, ["-n_particles", 8, "-steps", 10, "-output_interval", 10, "-output_file", hs, "-monitor_interval", 0])
    with h5py.File(hs, "r") as f:
        check("sphere runs store no surfaces", "shapes" not in f and "surface" not in f["snapshot_000010"])
    # -output_surfaces 0 turns them off.
    hn = os.path.join(d, "off.h5")
    run(exe, common + ["-steps", 10, "-output_interval", 10, "-output_file", hn, "-output_surfaces", 0])
    with h5py.File(hn, "r") as f:
        check("-output_surfaces 0 stores no surfaces", "shapes" not in f and "surface" not in f["snapshot_000010"])
finish()
