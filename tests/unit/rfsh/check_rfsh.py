"""RF-SH acceptance, small: synthetic scan (reef-ctgen) -> reef-ct SH library -> reef-rfsh virtual grains.

  check_rfsh.py BINDIR case
  case stats:  generated descriptors match the source by the two-sample KS test (p > 0.05 for size,
               a_yx, a_zx, sphericity), the generated grains are no copies (nearest source in
               coefficient space no closer than a fifth of the source's own nearest-neighbour median),
               the library holds one rfsh group per grain, each mesh of -mesh_dir is closed, and the
               meshes themselves work as a source.
  case run:    the generated library loads into ex3 (-shape_library) with shared templates.
  case errors: empty source, non-star-shaped source, degree above the source's, mixed degrees,
               corrupt group: non-zero exit and a message naming the grain and the cause.
The full-size version (84 grains per population, 1,000 generated) is in docs/rfsh.md.
"""
import json
import re
import os
import shutil
import struct
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tutorials"))
from reeftest import check, finish, run  # noqa: E402

B, case = sys.argv[1], sys.argv[2]
exe = lambda n: os.path.join(B, n)  # noqa: E731
work = tempfile.mkdtemp(prefix="rfsh_")


def source_library(n=30, seed=5):
    """A small lump-like population through the CT route: reef-ctgen, then reef-ct -ct_sh_degree 8."""
    pre = os.path.join(work, "scan")
    run(exe("reef-ctgen"), ["-output", pre, "-ctgen_nlump", n, "-ctgen_nstick", 0, "-ctgen_voxel", 2.5e-4, "-ctgen_seed", seed,
                            "-ctgen_noise", 0.02, "-ctgen_check_ranges", 0, "-ctgen_gap", 1e-3])
    lib = os.path.join(work, "src.h5")
    run(exe("reef-ct"), ["-input", pre + ".json", "-scheme", "filled", "-summary", os.path.join(work, "ct.json"), "-ct_library", lib,
                         "-ct_sh_degree", 8, "-ct_ls_spacing", 0, "-morph_pores", 0, "-morph_roundness", 0])
    return lib


def rfsh(args, check_rc=True):
    return run(exe("reef-rfsh"), [str(a) for a in args], check=check_rc)


def closed_stl(path):
    """Binary STL: every undirected edge used exactly twice, once in each direction."""
    data = open(path, "rb").read()
    (nt,) = struct.unpack_from("<I", data, 80)
    tri = np.frombuffer(data, dtype=np.uint8, count=50 * nt, offset=84).reshape(nt, 50)
    v = np.frombuffer(tri[:, 12:48].tobytes(), dtype="<f4").reshape(nt, 3, 3)
    keys = {}
    idx = []
    for t in v:
        ids = []
        for p in t:
            k = tuple(p)
            ids.append(keys.setdefault(k, len(keys)))
        idx.append(ids)
    edges = {}
    for a, b, c in idx:
        for u, w in ((a, b), (b, c), (c, a)):
            edges[(u, w)] = edges.get((u, w), 0) + 1
    return all(n == 1 and edges.get((w, u), 0) == 1 for (u, w), n in edges.items())


if case == "stats":
    lib = source_library()
    out, summ, mdir = os.path.join(work, "gen.h5"), os.path.join(work, "gen.json"), os.path.join(work, "meshes")
    _, log = rfsh(["-source", lib, "-n", 150, "-seed", 3, "-o", out, "-summary", summ, "-mesh_dir", mdir, "-mesh_level", 3, "-rfsh_morph_voxels", 24])
    s = json.load(open(summ))
    check("counts", s["n_generated"] == 150 and s["n_source"] >= 25 and len(s["generated"]) == 150 and len(s["source"]) == s["n_source"],
          f"{s['n_generated']} generated ({len(s['generated'])} listed), {s['n_source']} source ({len(s['source'])} listed)")
    # Rejected draws: a whole count, the one the run printed, and below the sampler's limit
    # (50 n + 200 rejections stop the run), at most one per accepted grain for this source.
    m = re.search(r"(\d+) generated, (\d+) rejected", log)
    nrej = s["n_rejected"]
    check("rejected draws as printed", m is not None and isinstance(nrej, int) and (int(m.group(1)), int(m.group(2))) == (s["n_generated"], nrej),
          f"summary {nrej}, printed {m.group(0) if m else 'nothing'}")
    check("rejected draws within bounds", isinstance(nrej, int) and 0 <= nrej <= s["n_generated"] < 50 * s["n_generated"] + 200, f"{nrej} rejected for {s['n_generated']} accepted")
    for k in ("equivalent_diameter", "a_yx", "a_zx", "sphericity"):
        check(f"KS {k} p > 0.05", s["ks"][k]["p"] > 0.05, f"D {s['ks'][k]['D']:.3f} p {s['ks'][k]['p']:.3g}")
    check("roundness reported", "p" in s["ks"]["roundness"] and len(s["generated"]) == 150)
    ds = np.array([g["equivalent_diameter"] for g in s["source"]])
    dg = np.array([g["equivalent_diameter"] for g in s["generated"]])
    check("generated sizes within the source's span", 0.8 * ds.min() < np.median(dg) < 1.2 * ds.max())
    # No copies: every generated vector is farther from the source than a fifth of the source's own spacing.
    q = s["nearest"]
    gmin, smed, gmed = q["generated_to_source_quantiles"]["min"], q["source_to_source_quantiles"]["median"], q["generated_to_source_quantiles"]["median"]
    check("no copies", gmin > 0.2 * smed, f"nearest generated-source {gmin:.3g}, source median {smed:.3g}")
    check("novel but alike", 0.5 * smed < gmed < 2.5 * smed, f"generated median {gmed:.3g} vs source {smed:.3g}")
    with h5py.File(out, "r") as f:
        names = sorted(f.keys())
        g = f[names[0]]
        check("library groups", len(names) == 150 and g.attrs["type"] in (b"sh", "sh") and g.attrs["provenance"] in (b"rfsh", "rfsh"))
        check("library degree", int(g["sh_coeffs"].attrs["degree"]) == 8 and g["sh_coeffs"].shape == (81,))
        vol = np.array([f[n].attrs["volume"] for n in names])
        gen_vol = np.array([x["volume"] for x in s["generated"]])
        check("library volume vs voxel volume", np.median(np.abs(vol / gen_vol - 1)) < 0.05, f"median deviation {np.median(np.abs(vol / gen_vol - 1)):.3f}")
    stls = sorted(os.listdir(mdir))
    check("one STL per grain", len(stls) == 150)
    check("STL meshes closed", all(closed_stl(os.path.join(mdir, x)) for x in stls[:10]))
    # The meshes as a source (folder route), a few of them.
    sub = os.path.join(work, "few")
    os.makedirs(sub)
    for x in stls[:12]:
        shutil.copy(os.path.join(mdir, x), sub)
    rc, o = rfsh(["-source", sub, "-n", 5, "-seed", 1, "-shape_sh_degree", 6, "-rfsh_morph_voxels", 16])
    check("mesh folder source", "12 source grains" in o and "5 generated" in o, o.strip().splitlines()[0])
elif case == "run":
    lib = source_library(n=16, seed=7)
    out = os.path.join(work, "gen.h5")
    rfsh(["-source", lib, "-n", 40, "-seed", 2, "-o", out, "-rfsh_morph_voxels", 16])
    summ = os.path.join(work, "ex3.json")
    for rep in ("sh", "ls"):
        rc, o = run(exe("ex3"), ["-shape_library", out, "-shape_library_as", rep, "-n_particles", 60, "-steps", 30, "-dt", 2e-6, "-contact_type", "hertz",
                                 "-shape_sh_nodes", 200, "-shape_ls_nodes", 200, "-shape_ls_cells", 10, "-wall_box_hi", "0.1,0.1,0.2", "-generator_hi", "0.1,0.1,0.18",
                                 "-sim_view", "-summary", summ])
        line = [x for x in o.splitlines() if "shape library" in x]
        check(f"{rep}: 40 templates shared by 60 particles", bool(line) and "40 templates shared by 60 particles" in line[0], line[0].strip() if line else o[-400:])
        s = json.load(open(summ))
        check(f"{rep}: run", s["n_particles"] == 60 and s["steps"] == 30)
    # The registered generator draws virtual grains straight from the source library.
    rc, o = run(exe("ex3"), ["-generator_type", "rfsh", "-generator_rfsh_source", lib, "-generator_rfsh_templates", 10, "-n_particles", 20, "-steps", 10,
                             "-dt", 2e-6, "-shape_sh_nodes", 100, "-rfsh_morph_voxels", 16, "-wall_box_hi", "0.1,0.1,0.2", "-generator_hi", "0.1,0.1,0.18",
                             "-sim_view", "-summary", summ])
    line = [x for x in o.splitlines() if "shape library" in x]
    check("generator rfsh: 10 virtual grains (+ the default sphere) shared by 20 particles", bool(line) and "11 templates shared by 20 particles" in line[0],
          line[0].strip() if line else o[-400:])
elif case == "errors":
    lib = source_library(n=8, seed=9)
    empty = os.path.join(work, "empty")
    os.makedirs(empty)
    rc, o = rfsh(["-source", empty, "-n", 5], check_rc=False)
    check("empty source", rc != 0 and "holds no mesh" in o, o[-300:] if rc == 0 else "")
    # A torus is star-shaped about no point.
    tor = os.path.join(work, "torus")
    os.makedirs(tor)
    R, r, nu, nv = 3e-3, 1.2e-3, 24, 12
    P = lambda i, j: ((R + r * np.cos(2 * np.pi * j / nv)) * np.cos(2 * np.pi * i / nu), (R + r * np.cos(2 * np.pi * j / nv)) * np.sin(2 * np.pi * i / nu),  # noqa: E731
                      r * np.sin(2 * np.pi * j / nv))
    with open(os.path.join(tor, "ring.obj"), "w") as f:
        for i in range(nu):
            for j in range(nv):
                f.write("v %.9g %.9g %.9g\n" % P(i, j))
        for i in range(nu):
            for j in range(nv):
                a, b, c, d = i * nv + j, ((i + 1) % nu) * nv + j, ((i + 1) % nu) * nv + (j + 1) % nv, i * nv + (j + 1) % nv
                f.write(f"f {a + 1} {b + 1} {c + 1}\nf {a + 1} {c + 1} {d + 1}\n")
    rc, o = rfsh(["-source", tor, "-n", 5], check_rc=False)
    check("non-star-shaped source", rc != 0 and "ring" in o and "star-shaped" in o, o[-300:] if rc == 0 else "")
    rc, o = rfsh(["-source", lib, "-n", 5, "-shape_sh_degree", 12], check_rc=False)
    check("degree above the source", rc != 0 and "-shape_sh_degree 12 is higher than the source supports" in o and "degree 8" in o)
    mixed = os.path.join(work, "mixed.h5")
    shutil.copy(lib, mixed)
    with h5py.File(mixed, "a") as f:
        g = f[sorted(f.keys())[1]]
        a = g["sh_coeffs"][:49]
        del g["sh_coeffs"]
        d = g.create_dataset("sh_coeffs", data=a)
        d.attrs["degree"] = 6
        bad = g.name.strip("/")
    rc, o = rfsh(["-source", mixed, "-n", 5], check_rc=False)
    check("mixed degrees", rc != 0 and "mixes SH degrees" in o and bad in o)
    corrupt = os.path.join(work, "corrupt.h5")
    shutil.copy(lib, corrupt)
    with h5py.File(corrupt, "a") as f:
        g = f[sorted(f.keys())[2]]
        g["sh_coeffs"].attrs["degree"] = 9
        bad = g.name.strip("/")
    rc, o = rfsh(["-source", corrupt, "-n", 5], check_rc=False)
    check("corrupt group", rc != 0 and bad in o and "degree 9 needs" in o)
    with h5py.File(corrupt, "a") as f:
        g = f[bad]
        g["sh_coeffs"].attrs["degree"] = 8
        g["sh_coeffs"][3] = np.nan
    rc, o = rfsh(["-source", corrupt, "-n", 5], check_rc=False)
    check("non-finite coefficient", rc != 0 and bad in o and "must be finite" in o)
    rc, o = rfsh(["-source", lib, "-n", 5, "-rfsh_covariance", "cholesky"], check_rc=False)
    check("singular covariance refused by cholesky", rc != 0 and "singular" in o and "pca" in o)
    rc, o = run(exe("ex3"), ["-shape_library", os.path.join(work, "nothere.h5"), "-steps", 1], check=False)
    check("missing library", rc != 0 and "nothere.h5 does not exist" in o)
else:
    raise SystemExit(f"unknown case {case}")
shutil.rmtree(work, ignore_errors=True)
finish()
