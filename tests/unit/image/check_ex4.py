#!/usr/bin/python3
"""Runs ex4 small and checks its summary against the synthetic truth.

At 100 um voxels the small pores are below the resolution, so the solid volume is
not checked here (tests/unit/image/test_ct.cpp does that at 40 um); the particle
count, the void-filled volume (within 3 %) and the shape library are."""
import json, os, subprocess, sys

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
for p in s["particles"]:
    for k in ("label", "voxels", "solid_volume", "apparent_volume", "porosity", "equivalent_diameter", "a_yx", "a_zx", "sphericity", "roundness", "centroid"):
        assert k in p, k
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
