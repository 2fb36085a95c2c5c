"""Sleeping grains in the column collapse (-sleep_velocity): grains that fall asleep in the
fill are woken for the relax and those asleep at the end of it are woken at the gate, so no
grain sleeps on with the support the gate took away: on the tiny column of spheres the
progress lines count the woken grains, the deposit rests with nothing lost, every grain at
the end lies on the floor or touches another grain (none hangs in the air), and without
sleeping nothing is woken.

usage: check_collapse_sleep.py EX5
"""
import json
import os
import re
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import TINY_COLLAPSE, check, finish, run  # noqa: E402

ex5 = sys.argv[1]
R = 0.0015  # TINY_COLLAPSE's sphere radius
SLEEP = ["-sleep_velocity", "0.01", "-sleep_force", "0.5", "-sleep_steps", "200"]

with tempfile.TemporaryDirectory() as d:
    def ex5run(name, extra):
        s, h = os.path.join(d, name + ".json"), os.path.join(d, name + ".h5")
        _, out = run(ex5, TINY_COLLAPSE + ["-summary", s, "-output_file", h, "-options_left_error"] + extra)
        return json.load(open(s)), out, h

    s, out, h5 = ex5run("sleep", SLEEP)
    m = re.search(r"^relax: woke the (\d+) grains asleep at the end of the fill", out, re.M)
    g = re.search(r"^collapse: woke the (\d+) grains asleep at the gate", out, re.M)
    check("grains asleep in the fill woken for the relax", m is not None and int(m.group(1)) > 0, m.group(0) if m else out[-300:])
    check("grains asleep at the gate woken", g is not None and 0 < int(g.group(1)) <= s["n_initial"], g.group(0) if g else "")
    check("the deposit rests, nothing lost", s["at_rest"] and s["lost"] == 0, f"lost {s['lost']}")
    check("the column spread (dL/L_i > 0.3, H_f < H_i)", s["runout_ratio"] > 0.3 and s["final_height"] < s["initial_height"],
          f"dL/L_i {s['runout_ratio']:.2f}, H_f {s['final_height']:.4f} m")
    with h5py.File(h5, "r") as f:
        snaps = sorted((k for k in f if k.startswith("snapshot_")), key=lambda k: int(k.split("_")[1]))
        x = f[snaps[-1]]["position"][:].reshape(-1, 3)
        ends = np.vstack([f["contacts_final"]["x_a"][:].reshape(-1, 3), f["contacts_final"]["x_b"][:].reshape(-1, 3)])
    # A grain touches another when its centre is one end of a contact pair (the same final state).
    d2 = ((x[:, None, :] - ends[None, :, :]) ** 2).sum(axis=2)
    touching = (d2.min(axis=1) if len(ends) else np.full(len(x), np.inf)) < 1e-18
    floating = [i for i in range(len(x)) if not touching[i] and x[i, 2] > R + 1e-4]
    check("every grain on the floor or touching another", not floating, f"{len(floating)} of {len(x)} in the air, e.g. z = {x[floating[0], 2]:.4f} m" if floating else f"{len(x)} grains")

    s0, out0, _ = ex5run("awake", [])
    check("without sleeping nothing is woken", "woke the" not in out0)
finish()
