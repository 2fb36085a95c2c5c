#!/usr/bin/python3
"""reef-ct on bad and extreme input: components of a few voxels (the inscribed-sphere
search once walked out of such grains and never ended) finish in seconds with an
inscribed radius no larger than half the grain's smallest extent; a volume of
thousands of one-voxel components is refused before the per-particle work, naming
-ct_max_particles and the header's byte_order; a wrong byte_order is pointed at;
every output path is checked before any work; -help exits 0 with the options."""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

exe = sys.argv[1]
failures = []


def check(name, cond, detail=""):
    print(f"{'ok  ' if cond else 'FAIL'} {name} {detail}")
    if not cond:
        failures.append(name)


def run(args, timeout=60):
    t = time.time()
    p = subprocess.run([exe] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    return p.returncode, p.stdout, time.time() - t


def volume(d, name, v, h=1e-3, order="little"):
    v.astype("<u2" if v.dtype == np.uint16 else v.dtype).tofile(os.path.join(d, name + ".raw"))
    hdr = os.path.join(d, name + ".json")
    json.dump({"dims": list(v.shape[::-1]), "voxel_size": h, "dtype": str(v.dtype), "byte_order": order, "data": name + ".raw"}, open(hdr, "w"))
    return hdr


with tempfile.TemporaryDirectory() as d:
    tiny = {"one voxel": [(10, 10, 10)], "2x2x2 block": [(10 + i, 10 + j, 10 + k) for i in (0, 1) for j in (0, 1) for k in (0, 1)],
            "line of 3": [(10, 10, 10 + i) for i in range(3)], "bent 4": [(10, 10, 10), (10, 10, 11), (10, 11, 11), (11, 11, 11)]}
    for name, vox in tiny.items():
        v = np.zeros((20, 20, 20), np.uint8)
        for k, j, i in vox:
            v[k, j, i] = 200
        hdr = volume(d, name.replace(" ", "_"), v)
        morph = os.path.join(d, "m.json")
        rc, out, t = run(["-input", hdr, "-ct_wiener", 0, "-ct_threshold", 100, "-ct_morph", morph])
        check(f"{name}: runs to the end", rc == 0 and t < 30, f"(rc {rc}, {t:.1f} s)" + ("" if rc == 0 else out[-800:]))
        if rc == 0:
            p = json.load(open(morph))["particles"][0]
            check(f"{name}: {len(vox)} voxel(s), solid volume {len(vox)} mm^3", p["voxels"] == len(vox) and abs(p["solid_volume"] - len(vox) * 1e-9) < 1e-18)
            check(f"{name}: 0 < r_ins <= half the smallest extent", 0 < p["r_ins"] <= 0.5 * min(p["L"]) * (1 + 1e-9), f"(r_ins {p['r_ins']:.4g} m, L {p['L']})")

    # Thousands of isolated voxels: refused before the per-particle stage.
    v = np.zeros((40, 40, 40), np.uint8)
    v[::2, ::2, ::2] = 200
    hdr = volume(d, "specks", v, h=1e-4)
    s = os.path.join(d, "specks_summary.json")
    rc, out, t = run(["-input", hdr, "-ct_wiener", 0, "-ct_threshold", 100, "-ct_min_volume", 1e-12, "-ct_max_particles", 1000, "-summary", s])
    check("8000 one-voxel components refused", rc != 0 and "-ct_max_particles 1000" in out and "byte_order" in out and "8000 components" in out, out[-600:] if rc == 0 else "")
    check("... within seconds, leaving no summary", t < 20 and not os.path.exists(s), f"({t:.1f} s)")
    rc, out, t = run(["-input", hdr, "-ct_max_particles", 0])
    check("-ct_max_particles 0 refused", rc != 0 and "-ct_max_particles" in out)

    # A byte-swapped header: noise, pointed at. Little-endian grey volume read as big-endian.
    rng = np.random.default_rng(1)
    z, y, x = np.mgrid[:48, :48, :48]
    g = 5000 + 500 * rng.standard_normal((48, 48, 48))
    g[(x - 24) ** 2 + (y - 24) ** 2 + (z - 24) ** 2 < 10 ** 2] += 25000
    hdr = volume(d, "swapped", np.clip(g, 0, 65535).astype(np.uint16), h=1e-4, order="big")
    rc, out, t = run(["-input", hdr, "-ct_min_volume", 1e-12, "-ct_connectivity", 6, "-ct_morph_descriptors", 0, "-ct_ls_spacing", 0, "-ct_porosity_factors", 1], timeout=120)
    check("a wrong byte_order is pointed at", "byte_order" in out and "noise, not grains" in out, out[-600:])

    # Output paths are checked before the volume is read.
    hdr1 = os.path.join(d, "one_voxel.json")
    for opt in ("-summary", "-ct_csv", "-ct_morph", "-ct_library"):
        bad = "/nonexistent/dir/out.x"
        rc, out, t = run(["-input", hdr1, "-ct_wiener", 0, "-ct_threshold", 100, opt, bad])
        check(f"{opt} into a missing folder refused at start", rc != 0 and f"Output file of {opt} cannot be written" in out and "/nonexistent/dir" in out, out[-400:] if rc == 0 else "")
    rc, out, t = run(["-input", hdr1, "-ct_wiener", 0, "-ct_threshold", 100, "-ct_mesh", "stl", "-ct_output_dir", "/nonexistent/dir"])
    check("-ct_output_dir missing refused at start", rc != 0 and "-ct_output_dir" in out and "/nonexistent/dir" in out)

    rc, out, t = run(["-help"])
    check("-help exits 0", rc == 0, f"(rc {rc})")
    for o in ("-input", "-ct_max_particles", "-ct_min_volume", "-ct_sh_degree", "-ct_ls_spacing <0.0002,0>", "-ct_porosity_factors <1,2,3,4,5,6,7,8,9,10>"):
        check(f"-help lists {o}", o in out)
if failures:
    raise SystemExit(f"{len(failures)} check(s) failed: {', '.join(failures)}")
print("all checks passed")
