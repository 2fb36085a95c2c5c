"""ex3 on 1 and 2 ranks gives the same trajectories (friction and contact
history included), HDF5 snapshots read back to the final state, and a
checkpoint restarts the run exactly."""
import csv
import os
import sys
import tempfile

import h5py
import numpy as np

from reeftest import run, check, close, finish

exe, opts = sys.argv[1], sys.argv[2]
base = ["-options_file", opts, "-n_particles", 400, "-monitor_interval", 0, "-generator_velocity", "0.3,0,-0.5"]


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r[k]) for k in ("gid", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")] for r in rows])


with tempfile.TemporaryDirectory() as d:
    f1, f2 = os.path.join(d, "r1.csv"), os.path.join(d, "r2.csv")
    run(exe, base + ["-steps", 4000, "-final_state", f1])
    _, out = run(exe, base + ["-steps", 4000, "-final_state", f2, "-log_view"], np=2)
    a, b = load(f1), load(f2)
    check("same particles", a.shape == b.shape and np.array_equal(a[:, 0], b[:, 0]))
    dx = np.max(np.abs(a[:, 1:4] - b[:, 1:4]))
    dv = np.max(np.abs(a[:, 4:] - b[:, 4:]))
    print(f"1 vs 2 ranks: max position difference {dx:.3e} m, max velocity difference {dv:.3e}")
    check("positions agree to round-off", dx <= 1e-12)
    check("velocities agree to round-off", dv <= 1e-9)
    check("particles touched (spin from friction)", np.max(np.abs(a[:, 7:])) > 0)
    # The bottom layer bounces off the floor (Hertz, e = 0.5) and is airborne again at step 4000.
    # Grains that met nothing between steps 3900 and 4000 flew freely: same horizontal velocity and
    # spin, v_z less g dt, and displacement v dt + g dt^2 / 2 (velocity Verlet is exact under
    # constant force), to round-off.
    f0 = os.path.join(d, "r0.csv")
    run(exe, base + ["-steps", 3900, "-final_state", f0])
    z0 = load(f0)
    t, g = 100 * 1e-5, np.array([0, 0, -9.81])
    free = np.all(np.abs(a[:, 4:7] - (z0[:, 4:7] + g * t)) < 1e-12, axis=1) & np.all(a[:, 7:] == z0[:, 7:], axis=1)
    disp = a[:, 1:4] - z0[:, 1:4]
    err = float(np.max(np.abs(disp[free] - (z0[free, 4:7] * t + 0.5 * g * t * t)))) if free.any() else 1.0
    check("some grains in free flight, some in contact", 0 < free.sum() < len(a), f"({free.sum()} of {len(a)} free)")
    close("free grains: displacement v t + g t^2/2 over the last 100 steps (m)", err, 0.0, atol=1e-13)
    airborne = z0[free, 3] - 0.002
    check("the free grains are off the floor (bounced)", free.any() and airborne.min() > 0, f"(lowest gap {airborne.min() if free.any() else 0:.3g} m)")
    # Ghost exchange really happened on 2 ranks.
    ghosts = [l for l in out.splitlines() if l.startswith("ReefGhosts")]
    check("ghost exchange logged", len(ghosts) > 0)

    # HDF5 snapshots and XDMF sidecar.
    h5 = os.path.join(d, "out.h5")
    f3 = os.path.join(d, "r3.csv")
    run(exe, base + ["-steps", 1000, "-output_interval", 500, "-output_file", h5, "-output_fields", "velocity,gid", "-final_state", f3], np=2)
    c = load(f3)
    with h5py.File(h5, "r") as f:
        groups = sorted(f.keys())
        check("three snapshots (steps 0, 500, 1000)", groups == ["snapshot_000000", "snapshot_000500", "snapshot_001000"], str(groups))
        g = f["snapshot_001000"]
        pos, gid, vel = g["position"][()], g["gid"][()].ravel(), g["velocity"][()]
        order = np.argsort(gid)
        check("snapshot holds every particle", pos.shape == (400, 3))
        close("snapshot positions = final state", float(np.max(np.abs(pos[order] - c[:, 1:4]))), 0.0, atol=1e-15)
        close("snapshot velocities = final state", float(np.max(np.abs(vel[order] - c[:, 4:7]))), 0.0, atol=1e-15)
        close("snapshot time attribute", float(np.ravel(g.attrs["time"])[0]), 1000 * 1e-5, rtol=1e-12)
    xmf = open(os.path.join(d, "out.xmf")).read()
    check("XDMF lists the snapshots", xmf.count("<Grid Name=\"snapshot_") == 3 and "out.h5:/snapshot_001000/position" in xmf)

    # Exact restart: 600 steps straight = 300 steps + checkpoint + 300 steps (on 2 ranks, then 1).
    fa, fb, ck = os.path.join(d, "a.csv"), os.path.join(d, "b.csv"), os.path.join(d, "ck.h5")
    run(exe, base + ["-steps", 600, "-final_state", fa])
    run(exe, base + ["-steps", 300, "-checkpoint", ck], np=2)
    run(exe, base + ["-steps", 300, "-restart", ck, "-final_state", fb])
    A, B = load(fa), load(fb)
    close("restart positions", float(np.max(np.abs(A[:, 1:4] - B[:, 1:4]))), 0.0, atol=1e-12)
    close("restart velocities", float(np.max(np.abs(A[:, 4:] - B[:, 4:]))), 0.0, atol=1e-9)
finish()
