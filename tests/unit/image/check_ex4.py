#!/usr/bin/python3
"""Runs ex4 small and checks its summary against the synthetic truth.

At 100 um voxels the small pores are below the resolution, so the solid volume is
not checked here (tests/unit/image/test_ct.cpp does that at 40 um); the particle
count, the void-filled volume (within 3 %) and the shape library are."""
import json, math, os, subprocess, sys

import h5py

exe, opts, out = sys.argv[1:4]
os.makedirs(out, exist_ok=True)
summary = os.path.join(out, "ex4_small.json")
subprocess.run([exe, "-options_file", opts, "-ex4_dir", out, "-summary", summary, "-options_left", "0"], check=True)
s = json.load(open(summary))
assert s["placed"] == 2 and len(s["particles"]) == 2, s["particles"]
assert sorted(c["truth_label"] for c in s["comparison"]) == [1, 2], s["comparison"]
for c in s["comparison"]:
    assert c["centroid_distance"] < 0.5e-3, c
    assert abs(c["apparent_volume_error"]) < 0.03, c
    assert 0.05 < c["porosity"] < c["truth_porosity"] + 0.02, c
h = 1e-4  # the scan's voxel (share/options/ex4.opts)
for p in s["particles"]:
    # The descriptors' own definitions (paper section 2.2) tie them together.
    assert abs(p["solid_volume"] - p["voxels"] * h ** 3) <= 1e-9 * p["solid_volume"], p  # scheme voids: voxels of the solid
    assert abs(p["porosity"] - (1 - p["solid_volume"] / p["apparent_volume"])) < 1e-12, p
    assert abs(p["equivalent_diameter"] - (6 * p["apparent_volume"] / math.pi) ** (1 / 3)) < 1e-12, p
    assert 0 < p["a_zx"] <= p["a_yx"] <= 1, p  # L_short <= L_mid <= L_long
    assert 0 < p["sphericity"] <= 1 and 0 < p["roundness"] <= 1, p
    # The synthetic grains are 7-8 mm across (ex4.opts: -ctgen_dmin/-ctgen_dmax), measured on the void-filled shape.
    assert 6.5e-3 < p["equivalent_diameter"] < 8.5e-3, p
with h5py.File(s["library"], "r") as f:
    assert sorted(f.keys()) == ["p0001", "p0002"], list(f.keys())
    g = f["p0001"]
    assert g.attrs["type"] in (b"ls", "ls")
    assert abs(g.attrs["spacing"] - 2e-4) < 1e-12
    nx, ny, nz = g.attrs["dims"]
    assert g["phi"].shape == (nz, ny, nx)
    assert "ls_100um" in g
full = json.load(open(os.path.join(out, "morphology.json")))
for p in full["particles"]:
    por = [c["porosity"] for c in p["porosity_curve"]]
    assert por[-1] < por[0], por
print("ex4 small: OK")
