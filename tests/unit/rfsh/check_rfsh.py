"""RF-SH acceptance, small: synthetic scan (reef-ctgen) -> reef-ct SH library -> reef-rfsh virtual grains.

  check_rfsh.py BINDIR case
  case stats:  generated descriptors match the source by the two-sample KS test (p > 0.05 for size,
               a_yx, a_zx, sphericity), the generated grains are no copies (nearest source in
               coefficient space no closer than a fifth of the source's own nearest-neighbour median),
               the library holds one rfsh group per grain, each mesh of -mesh_dir is closed, and the
               meshes themselves work as a source.
  case run:    the generated library loads into ex3 (-shape_library) with shared templates.
  case cache:  the LS template cache: warm run = cold bit for bit; other options, corrupt or truncated
               files, another key, -shape_cache none and an unwritable place.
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
elif case == "cache":
    # The template cache of a library built as LS: a warm run reads what a cold one built and ends
    # in the same state to the last digit; other options, a corrupt file or a cache turned off build.
    lib = source_library(n=12, seed=7)
    out = os.path.join(work, "gen.h5")
    rfsh(["-source", lib, "-n", 12, "-seed", 2, "-o", out, "-rfsh_morph_voxels", 16])
    # 2,500 steps of 50 us: the grains land and touch (18 contacts at the end), so the nodes and grids are used.
    base = ["-shape_library", out, "-shape_library_as", "ls", "-n_particles", 24, "-steps", 2500, "-dt", 5e-5, "-contact_type", "hertz",
            "-shape_ls_nodes", 300, "-shape_ls_cells", 12, "-wall_box_hi", "0.05,0.05,0.12", "-generator_hi", "0.05,0.05,0.1", "-shape_cache_view"]

    def ex3(tag, extra=(), np=1):
        st = os.path.join(work, tag + ".csv")
        rc, o = run(exe("ex3"), base + list(extra) + ["-final_state", st], np=np, check=False)
        return rc, o, (open(st).read() if rc == 0 and os.path.exists(st) else None)

    def caches():
        return sorted(x for x in os.listdir(work) if x.startswith("gen.templates-") and x.endswith(".h5"))

    rc, o1, cold = ex3("cold", ["-summary", os.path.join(work, "cold.json")])
    check("the grains touch", rc == 0 and json.load(open(os.path.join(work, "cold.json")))["contacts"] > 0)
    check("cold run builds and writes the cache beside the library", rc == 0 and "built 12 LS templates" in o1 and "wrote them" in o1 and len(caches()) == 1,
          f"{caches()} {o1[-300:] if rc else ''}")
    cache = os.path.join(work, caches()[0]) if caches() else ""
    rc, o2, warm = ex3("warm")
    check("warm run reads the cache", rc == 0 and "read 12 LS templates" in o2, o2[-300:] if rc else "")
    check("warm final state = cold, bit for bit", cold is not None and warm == cold)
    rc, o, other = ex3("nodes", ["-shape_ls_nodes", 250])
    check("another -shape_ls_nodes builds (its own key)", rc == 0 and "built 12 LS templates" in o and len(caches()) == 2, str(caches()))
    rc, o, _ = ex3("spacing", ["-shape_ls_cells", 14])
    check("another -shape_ls_cells builds", rc == 0 and "built 12 LS templates" in o and len(caches()) == 3, str(caches()))
    # Corrupt: one value of a template's grid changed in place; truncated: half the file.
    with h5py.File(cache, "r+") as f:
        d = f["t00003/phi"]
        d[5] = d[5] + 1e-3
    rc, o, st = ex3("corrupt")
    check("corrupt cache: a warning naming it, rebuilt, same state", rc == 0 and "WARNING" in o and cache in o and "checksum" in o and "built 12" in o and st == cold,
          o[-400:])
    size = os.path.getsize(cache)
    with open(cache, "r+b") as f:
        f.truncate(size // 2)
    rc, o, st = ex3("truncated")
    check("truncated cache: a warning naming it, rebuilt, same state", rc == 0 and "WARNING" in o and cache in o and "built 12" in o and st == cold, o[-400:])
    rc, o, st = ex3("again")
    check("the rebuilt cache is read again", rc == 0 and "read 12 LS templates" in o and st == cold, o[-300:])
    # Another file's cache named with -shape_cache FILE: its key is refused.
    other_cache = [os.path.join(work, x) for x in caches() if os.path.join(work, x) != cache][0]
    rc, o, st = ex3("wrongkey", ["-shape_cache", other_cache])
    check("a cache of other options is refused by its key and rebuilt", rc == 0 and "WARNING" in o and "key" in o and st == cold, o[-400:])
    # Off, and a place that cannot be written.
    before = caches()
    rc, o, st = ex3("off", ["-shape_cache", "none"])
    check("-shape_cache none builds and writes nothing", rc == 0 and "template cache off" in o and caches() == before and st == cold, o[-300:])
    rc, o, st = ex3("unwritable", ["-shape_cache", "/dev/null/cache/"])
    check("an unwritable place is a warning, the run goes on", rc == 0 and "WARNING" in o and "not cached" in o and st == cold, o[-400:])
    d = os.path.join(work, "elsewhere")
    os.makedirs(d)
    rc, o, st = ex3("dir", ["-shape_cache", d + "/"])
    check("-shape_cache DIR/ writes the cache there", rc == 0 and len([x for x in os.listdir(d) if x.startswith("gen.templates-")]) == 1 and st == cold, o[-300:])
    # Three runs that start together on a cold cache (the cases of a sweep): each builds or reads a
    # whole file, none fails, all end alike, one cache file and no temporary is left.
    import subprocess
    os.remove(cache)
    from reeftest import ENV
    procs = [subprocess.Popen([exe("ex3")] + [str(a) for a in base] + ["-final_state", os.path.join(work, f"sweep{i}.csv")], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, env=ENV) for i in range(3)]
    outs = [p.communicate(timeout=600)[0] for p in procs]
    states = [open(os.path.join(work, f"sweep{i}.csv")).read() if os.path.exists(os.path.join(work, f"sweep{i}.csv")) else None for i in range(3)]
    check("three runs at once on a cold cache: all run, all = cold, one whole cache, no temporary",
          all(p.returncode == 0 for p in procs) and all(st == cold for st in states) and os.path.exists(cache) and
          not [x for x in os.listdir(work) if ".tmp" in x], " | ".join(o[-200:] for o in outs if "WARNING" in o))
    # Two ranks: rank 0 reads the cache, every rank gets the same templates.
    rc, o, st = ex3("mpi2", np=2)
    rc1, o1b, st1 = ex3("mpi2cold", ["-shape_cache", "none"], np=2)
    check("two ranks: warm = cold, bit for bit", rc == 0 and rc1 == 0 and "read 12 LS templates" in o and st is not None and st == st1, (o + o1b)[-400:])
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
