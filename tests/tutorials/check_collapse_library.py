"""The demo's collapse with grains from a CT shape library (scripts/demo, quick-library.opts),
small: a synthetic scan of 8 lump-like grains (reef-ctgen, 0.3 mm voxels instead of the
demo's 20 grains at 0.25 mm) through reef-ct into an LS library, then ex5 with the demo's
option file. Checks: the library holds one ct template per grain of 7-11 mm; the packing
uses every template (several grains each); no grain is lost and the mass is conserved;
the column comes to rest with a repose angle of 15-40 deg (coral sand in the laboratory
30-35 deg, the quick ellipsoids 23-31 deg), a straight flank and dL/L_i in 0.3-2.5 (as the
tiny sphere collapse); quick-library.opts differs from quick.opts only in the lines it
says it changes.

usage: check_collapse_library.py BINDIR SOURCE_DIR
"""
import json
import os
import sys
import tempfile
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import check, close, finish, run  # noqa: E402

B, src = sys.argv[1], sys.argv[2]
exe = lambda n: os.path.join(B, n)  # noqa: E731
opts = os.path.join(src, "share", "options", "collapse")


def option_lines(path):
    return [l.split(None, 1) for l in open(path).read().splitlines() if l.strip() and not l.lstrip().startswith("#")]


# The demo's scene is quick.opts' but for the box height, the grains and dt.
changed = {"-collapse_box_height", "-dt"}
base = [o for o in option_lines(os.path.join(opts, "quick.opts")) if o[0] not in changed and not o[0].startswith("-shape_")]
lib_scene = [o for o in option_lines(os.path.join(opts, "quick-library.opts")) if o[0] not in changed and not o[0].startswith("-shape_")]
check("quick-library.opts is quick.opts but for box height, shapes and dt", base == lib_scene,
      str([o for o in base if o not in lib_scene] + [o for o in lib_scene if o not in base]))
lib_opts = dict((o[0], o[1] if len(o) > 1 else "") for o in option_lines(os.path.join(opts, "quick-library.opts")))
check("quick-library.opts names no library and no single shape", "-shape_library" not in lib_opts and "-shape_type" not in lib_opts
      and lib_opts.get("-shape_library_as") == "ls")

with tempfile.TemporaryDirectory() as d:
    t0 = time.time()
    run(exe("reef-ctgen"), ["-output", os.path.join(d, "scan"), "-ctgen_nlump", 8, "-ctgen_nstick", 0, "-ctgen_dmin", 0.007, "-ctgen_dmax", 0.011,
                            "-ctgen_voxel", 3e-4, "-ctgen_noise", 0.02, "-ctgen_gap", 1e-3, "-ctgen_seed", 1])
    lib = os.path.join(d, "grains.h5")
    run(exe("reef-ct"), ["-input", os.path.join(d, "scan.json"), "-scheme", "filled", "-ct_ls_spacing", 0, "-morph_pores", 0, "-morph_roundness", 0,
                         "-summary", os.path.join(d, "ct.json"), "-ct_library", lib])
    with h5py.File(lib, "r") as f:
        names = sorted(f.keys())
        kinds = {(f[n].attrs["type"], f[n].attrs["provenance"]) for n in names}
        deq = np.array([f[n].attrs["equivalent_diameter"] for n in names])
    dec = lambda b: b.decode() if isinstance(b, bytes) else b  # noqa: E731
    check("library: 8 templates", len(names) == 8, str(len(names)))
    check("library: CT level sets", {(dec(a), dec(b)) for a, b in kinds} == {("ls", "ct")}, str(kinds))
    check("library: grains of 7-11 mm", 0.0065 < deq.min() and deq.max() < 0.0115, f"{deq.min() * 1e3:.2f}-{deq.max() * 1e3:.2f} mm")
    print(f"library {time.time() - t0:.1f} s")

    t0 = time.time()
    pk, s = os.path.join(d, "packing.h5"), os.path.join(d, "s.json")
    _, out = run(exe("ex5"), ["-options_file", os.path.join(opts, "quick-library.opts"), "-shape_library", lib, "-collapse_packing", pk,
                              "-collapse_profile", os.path.join(d, "profile.csv"), "-summary", s, "-options_left_error"])
    s = json.load(open(s))
    print(f"ex5 {time.time() - t0:.1f} s")
    with h5py.File(pk, "r") as f:
        ck = f["checkpoint"]
        count = int(ck.attrs["shape_count"])
        drawn = np.bincount(ck["state"][:, 19].astype(int), minlength=count)
    check("the packing knows the library's 8 templates", count == 8, str(count))
    check("every template drawn (twice or more), none for 40 % of the grains", drawn.min() >= 2 and drawn.max() < 0.4 * drawn.sum(), str(drawn.tolist()))
    check("phases", all(p in out for p in ("fill: pack", "relax:", "trim:", "packing: written", "collapse: gate")))
    check("complete", s["complete"] and not s["packing_reused"])
    check("no grain lost", s["lost"] == 0 and s["n_particles"] == s["n_initial"], f"lost {s['lost']}, {s['n_initial']} -> {s['n_particles']}")
    close("mass conserved", s["mass_final"], s["mass_initial"], rtol=1e-14)
    check("about a hundred grains", 80 <= s["n_particles"] <= 180, str(s["n_particles"]))
    check("initial height within a grain of H_i", abs(s["initial_height"] - 0.05) < 0.011, f"{s['initial_height']:.4f} m")
    check("came to rest", s["at_rest"] and 0 < s["rest_time"] < 1.0, f"rest {s['rest_time']:.3f} s")
    check("H_f < H_i", s["final_height"] < s["initial_height"], f"{s['final_height']:.4f} vs {s['initial_height']:.4f}")
    check("repose angle in 15..40 deg", 15 <= s["repose_angle"] <= 40, f"{s['repose_angle']:.2f} deg")
    check("straight flank (R^2 > 0.8)", s["repose_fit_r2"] > 0.8 and s["repose_fit_bins"] >= 5, f"R^2 {s['repose_fit_r2']:.3f} over {s['repose_fit_bins']} bins")
    check("dL/L_i in 0.3..2.5", 0.3 <= s["runout_ratio"] <= 2.5, f"{s['runout_ratio']:.3f}")
    # An option file's -shape_type beside a library: a note that says it is not used, not an
    # unused-option failure (the run reuses the packing for a few steps).
    rc, out = run(exe("ex5"), ["-options_file", os.path.join(opts, "quick-library.opts"), "-shape_library", lib, "-collapse_packing", pk,
                               "-shape_type", "sphere", "-collapse_time", 0.01, "-collapse_rest_min_time", 1, "-output_file", os.path.join(d, "o.h5"),
                               "-options_left_error"], check=False)
    check("-shape_type beside a library: a note, not an unused option", rc == 0 and "Note: -shape_type sphere is not used: the grains are the templates of -shape_library"
          in out and "built as -shape_library_as ls" in out, out[-400:])
finish()
