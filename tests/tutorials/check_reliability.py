"""Reliability of ex3 and the tools against bad files and inputs (docs/validation.md,
"Bad input and faults"): each case either stops before any work with a message that
names the option, file or value and what is valid, leaving every file as it was, or
gives the correct result.

usage: check_reliability.py BINDIR SHARE_OPTIONS_DIR
"""
import hashlib
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import ENV, check, finish, run  # noqa: E402

bindir, optdir = sys.argv[1], sys.argv[2]
ex3 = os.path.join(bindir, "ex3")
E = ["-options_file", os.path.join(optdir, "ex3.opts"), "-monitor_interval", 0, "-dt_quiet"]
small = E + ["-n_particles", 27]


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest() if os.path.exists(path) else None


def refused(name, args, *needles, exe=ex3, untouched=(), absent=(), limit=None):
    """Non-zero exit (not a crash), every needle in the output, no step taken, the files of
    `untouched` byte for byte as before, none of `absent` created."""
    before = {p: digest(p) for p in untouched}
    t0 = time.time()
    rc, out = run(exe, args, check=False)
    el = time.time() - t0
    changed = [p for p in untouched if digest(p) != before[p]]
    made = [p for p in absent if os.path.exists(p)]
    ok = rc != 0 and rc not in (134, 136, 139) and all(n in out for n in needles) and "deposited" not in out and not changed and not made
    ok = ok and (limit is None or el < limit)
    check(name, ok, "" if ok else f"(rc {rc}, {el:.1f} s, changed {changed}, made {made}) output:\n{out[-1500:]}")
    return out


with tempfile.TemporaryDirectory() as d:
    P = lambda f: os.path.join(d, f)  # noqa: E731

    # N1: the insert generator before set-up (it looks at the particles already there).
    fs = P("insert.csv")
    rc, out = run(ex3, E + ["-n_particles", 200, "-steps", 0, "-generator_type", "insert", "-final_state", fs, "-summary", P("insert.json")], check=False)
    check("N1: -generator_type insert runs", rc == 0 and os.path.exists(fs), out[-800:])
    if rc == 0:
        x = np.loadtxt(fs, delimiter=",", skiprows=1)[:, 1:4]
        dmin = min(np.linalg.norm(x[i + 1:] - x[i], axis=1).min() for i in range(len(x) - 1))
        check("N1: 200 grains inserted without overlap (centres >= 2 r = 4 mm apart)", len(x) == 200 and dmin >= 0.004 - 1e-12, f"{len(x)} grains, closest {dmin * 1e3:.3f} mm")
        check("N1: inside the 0.1 m box", x[:, :2].min() >= 0.002 - 1e-12 and x[:, :2].max() <= 0.098 + 1e-12 and x[:, 2].min() >= 0.002 - 1e-12)
    rc, out = run(ex3, E + ["-n_particles", 200, "-t_final", 0.01, "-generator_type", "insert", "-summary", P("insert2.json")], check=False)
    check("N1: and steps (the reproducer: -t_final 0.01)", rc == 0 and json.load(open(P("insert2.json")))["steps"] == 1000, out[-600:])

    # N3: outputs that are one file, or an output over an input.
    a = P("a.h5")
    refused("N3: -summary and -checkpoint one file", small + ["-steps", 10, "-summary", a, "-checkpoint", a], "-summary", "-checkpoint", "same file", absent=[a])
    refused("N3: -output_file and -checkpoint one file", small + ["-steps", 10, "-output_interval", 5, "-output_file", a, "-checkpoint", a], "-output_file", "-checkpoint", absent=[a])
    refused("N3: the same file spelt two ways", small + ["-steps", 10, "-summary", P("s.json"), "-final_state", os.path.join(d, ".", "s.json")], "-summary", "-final_state",
            absent=[P("s.json")])
    refused("N3: -summary over the .xmf sidecar of -output_file", small + ["-steps", 10, "-output_interval", 5, "-output_file", P("o.h5"), "-summary", P("o.xmf")], "-output_file",
            "o.xmf", absent=[P("o.h5")])
    ck = P("ck.h5")
    run(ex3, small + ["-steps", 200, "-checkpoint", ck])
    refused("N3: -output_file over the -restart file", small + ["-steps", 10, "-restart", ck, "-output_interval", 5, "-output_file", ck], "-output_file", "-restart", "destroy",
            untouched=[ck])
    refused("N3: -summary over the -restart file", small + ["-steps", 10, "-restart", ck, "-summary", ck], "-summary", "input", untouched=[ck])
    rc, out = run(ex3, small + ["-steps", 10, "-restart", ck, "-checkpoint", ck], check=False)
    with h5py.File(ck, "r") as f:
        st = int(np.ravel(f["checkpoint"].attrs["step"])[0])
    check("N3: -restart and -checkpoint may be one file (it goes on)", rc == 0 and st == 210, f"rc {rc}, step {st}\n{out[-400:]}")
    refused("N3: a missing -restart file is refused at start", small + ["-steps", 10, "-restart", P("none.h5")], "-restart", "none.h5", "does not exist")

    # N4: a restart does not append to, or cut, another run's snapshot series.
    o = P("o300.h5")
    run(ex3, E + ["-n_particles", 64, "-steps", 400, "-output_interval", 100, "-output_file", o])
    ck27 = P("ck27.h5")
    run(ex3, small + ["-steps", 300, "-checkpoint", ck27])
    with h5py.File(o, "r") as f:
        groups0 = sorted(f.keys())
    refused("N4: restart onto another run's -output_file", small + ["-steps", 300, "-output_interval", 100, "-output_file", o, "-restart", ck27], o, "another run", "nothing was changed",
            untouched=[o, o[:-3] + ".xmf", ck27])
    with h5py.File(o, "r") as f:
        check("N4: its snapshots are all there", sorted(f.keys()) == groups0 and f["snapshot_000400/position"].shape == (64, 3), str(sorted(f.keys())))

    # N5: checkpoint rows and attributes are validated.
    def damaged(name, edit, *needles):
        bad = P("bad_" + name.replace(" ", "_") + ".h5")
        shutil.copy(ck, bad)
        with h5py.File(bad, "r+") as f:
            edit(f)
        refused(f"N5: {name}", small + ["-steps", 10, "-restart", bad], os.path.basename(bad), "damaged", *needles, untouched=[bad])

    def rows(f):
        s = f["checkpoint/state"]
        return s, s[()].reshape(-1, 22)

    def set_rows(f, r):
        s = f["checkpoint/state"]
        s[...] = r.reshape(s.shape)

    def dup(f):
        _, r = rows(f)
        r[1] = r[0]
        set_rows(f, r)

    def col(k, v, row=3):
        def e(f):
            _, r = rows(f)
            r[row, k] = v
            set_rows(f, r)
        return e

    def quat0(f):
        _, r = rows(f)
        r[2, 9:13] = 0
        set_rows(f, r)

    def attr(k, v, dtype):
        def e(f):
            del f["checkpoint"].attrs[k]
            f["checkpoint"].attrs.create(k, v, dtype=dtype)
        return e

    damaged("duplicated row", dup, "rows 0 and 1 both hold gid 0")
    damaged("NaN gid", col(21, np.nan), "row 3", "gid nan")
    damaged("gid past next_gid", col(21, 500), "row 3", "gid 500")
    damaged("flags 7", col(20, 7), "row 3", "flags 7")
    damaged("flags 1e9", col(20, 1e9), "row 3", "flags 1e+09")
    damaged("zero quaternion", quat0, "row 2", "quaternion (0, 0, 0, 0)", "norm 0")
    damaged("NaN velocity", col(4, np.nan), "row 3", "velocity is not finite")
    damaged("step -5", attr("step", -5, "i4"), "step -5 is negative")
    damaged("NaN time", attr("time", np.nan, "f8"), "time nan is not a finite time")

    # N6: an options file that includes itself, directly or through another.
    self_ = P("self.opts")
    open(self_, "w").write(f"-options_file {self_}\n")
    out = refused("N6: an options file that includes itself", ["-options_file", self_], "self.opts", "includes itself", limit=60)
    a_, b_ = P("a.opts"), P("b.opts")
    open(a_, "w").write(f"-n_particles 8\n-options_file {b_}\n")
    open(b_, "w").write(f"# loops back\n-options_file {a_}\n")
    refused("N6: a -> b -> a", ["-options_file", a_], "a.opts -> ", "b.opts -> ", "includes itself", limit=60)
    c_ = P("c.opts")
    open(c_, "w").write(f"-options_file {os.path.join(optdir, 'ex3.opts')}\n-options_file {os.path.join(optdir, 'ex3.opts')}\n-n_particles 8\n")
    rc, out = run(ex3, ["-options_file", c_, "-steps", 5, "-monitor_interval", 0, "-summary", P("c.json")], check=False)
    check("N6: one file included twice (no loop) still works", rc == 0 and json.load(open(P("c.json")))["n_particles"] == 8, out[-500:])

    # N7: shapes whose nodes cannot carry a contact are refused at set-up.
    ls = E + ["-n_particles", 20, "-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.003,0.002,0.002", "-contact_type", "feng", "-contact_kn", 2e3, "-dt", 2e-5]
    refused("N7: -shape_ls_nodes 1", ls + ["-t_final", 0.1, "-shape_ls_nodes", 1], "cannot carry a contact", "-shape_ls_nodes")
    refused("N7: -shape_ls_nodes 4", ls + ["-t_final", 0.1, "-shape_ls_nodes", 4], "cannot carry a contact", "-shape_ls_nodes")
    refused("N7: spheres without nodes on the node path", small + ["-steps", 10, "-shape_sphere_nodes", 0, "-contact_sphere_analytic", 0], "no surface nodes",
            "-contact_sphere_analytic", "-shape_sphere_nodes")
    fs = P("ls100.csv")
    rc, out = run(ex3, ls + ["-steps", 3000, "-shape_ls_nodes", 100, "-final_state", fs], check=False)
    z = np.loadtxt(fs, delimiter=",", skiprows=1)[:, 3] if rc == 0 else np.array([-1.0])
    check("N7: 100 nodes carry the grains: every centre stays above the floor by the short semi-axis",
          rc == 0 and z.min() > 0.002 * 0.9, f"rc {rc}, lowest centre {z.min() * 1e3:.3f} mm\n{out[-400:]}")

    # N13: the restart's scene check knows how pairs reach the law.
    refused("N13: restart with -contact_sphere_analytic 0", small + ["-steps", 10, "-restart", ck, "-contact_sphere_analytic", 0], "law differ",
            "-contact_sphere_analytic", untouched=[ck])
    refused("N13: restart with -contact_point_depth deepest (the default is smooth)", small + ["-steps", 10, "-restart", ck, "-contact_point_depth", "deepest"], "law differ", "-contact_point_depth",
            untouched=[ck])

    # N11: -options_left_error stops before the run, not after it.
    refused("N11: a misspelt option stops before the first step", E + ["-t_final", 0.3, "-n_partcles", 10, "-options_left_error", "-summary", P("n11.json")], "-n_partcles",
            "never used", "stopped before the run", absent=[P("n11.json")], limit=20)

    # N12: an allocation that fails is reported with its size.
    def limited():
        resource.setrlimit(resource.RLIMIT_AS, (3000000 * 1024, 3000000 * 1024))
    p = subprocess.run([ex3] + [str(x) for x in E + ["-n_particles", 100000000, "-t_final", 0.0001, "-checkpoint", P("big.h5")]], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, env=ENV, preexec_fn=limited, timeout=300)
    check("N12: out of memory is an error, not an abort", p.returncode not in (0, 134, 139) and "Out of memory" in p.stdout and "bytes" in p.stdout, f"rc {p.returncode}\n{p.stdout[-800:]}")
    check("N12: no file is left behind", not [f for f in os.listdir(d) if f.startswith("big.h5")])

    # N15: vector options take exactly their count; values out of range are refused.
    refused("N15: -gravity with 4 values", small + ["-steps", 5, "-gravity", "0,0,-9.81,5"], "-gravity", "0,0,-9.81,5", "at most 3")
    refused("N15: -domain_procs 2^32+1", small + ["-steps", 5, "-domain_procs", "4294967297,1,1"], "-domain_procs", "4294967297", "out of range")
    refused("N15: -dt_safety 5", small + ["-steps", 5, "-dt_safety", 5], "-dt_safety", "(0, 1]")
    refused("N15: -walls with more names than it takes", small + ["-steps", 5, "-walls", ",".join(f"w{i}" for i in range(17))], "-walls", "at most 16")
    reefct, ctgen = os.path.join(bindir, "reef-ct"), os.path.join(bindir, "reef-ctgen")
    open(P("x.json"), "w").write("{}\n")  # an input that exists: the options are refused before it is read
    for v in ("nan", "-1"):
        refused(f"N15: reef-ct -voxel_size {v}", ["-input", P("x.json"), "-voxel_size", v], "-voxel_size", "positive", exe=reefct)
    refused("N15: reef-ct -ct_porosity_factors 4294967297", ["-input", P("x.json"), "-ct_porosity_factors", "1,4294967297"], "-ct_porosity_factors", "4294967297", "1 to 4096",
            exe=reefct)
    refused("N15: reef-ctgen -ctgen_nlump -1", ["-output", P("g"), "-ctgen_nlump", -1, "-ctgen_nstick", 2], "-ctgen_nlump", "-1", "out of range", exe=ctgen, absent=[P("g.json")])
    refused("N3 (tools): reef-ctgen -output in a missing folder", ["-output", P("nodir/g")], "-output", "does not exist", exe=ctgen)

    # N14: a library whose level-set group cannot make a grain is said with its file and group.
    def library(name, phi, spacing, d_eq=0.004):
        path = P(name + ".h5")
        with h5py.File(path, "w") as f:
            f.attrs["format"] = np.bytes_("reefdem-shape-library")
            f.attrs["version"] = np.int64(1)
            g = f.create_group("g1")
            g.attrs["type"] = np.bytes_("ls")
            g.attrs["equivalent_diameter"] = d_eq
            g.attrs["spacing"] = spacing
            g.attrs["origin"] = -0.5 * spacing * (np.array(phi.shape[::-1]) - 1)
            g.attrs["dims"] = np.array(phi.shape[::-1], dtype=np.int64)
            g.create_dataset("phi", data=phi.astype(np.float32))
        return path

    n, h = 13, 5e-4
    c = (np.arange(n) - (n - 1) / 2) * h
    Z, Y, X = np.meshgrid(c, c, c, indexing="ij")
    ball = 0.002 - np.sqrt(X ** 2 + Y ** 2 + Z ** 2)
    lsrun = E + ["-n_particles", 8, "-steps", 5, "-contact_type", "feng", "-contact_kn", 2e3, "-shape_library_as", "ls", "-shape_ls_nodes", 200]
    lib = library("onesign", -np.abs(ball) - 1e-4, h)
    refused("N14: LS values of one sign name the file and group", lsrun + ["-shape_library", lib], "onesign.h5", "g1", "all zero or negative", "holds no surface")
    lib = library("km", ball, 1000.0)
    out = refused("N14: a 1 km spacing in a library is the library's fault", lsrun + ["-shape_library", lib], "km.h5", "g1", "spacing 1000", "damaged")
    check("N14: ... not an -shape_ls_spacing error", "-shape_ls_spacing" not in out.split("PETSc Option Table")[0])
    one = np.full((n, n, n), -h, dtype=float)
    one[n // 2, n // 2, n // 2] = 0.5 * h
    lib = library("onevoxel", one, h)
    refused("N14: a 1-voxel grain that no coarser grid can hold names the file and group", lsrun + ["-shape_library", lib, "-shape_ls_spacing", 0.003, "-dt", 1e-8],
            "Shape library", "onevoxel.h5", "group g1", "no interior")

    # N14: reef-ct's default -ct_ls_spacing 2e-4 on 80 um voxels makes a 160 um grid (not 240 um),
    # says so, and a run may then ask for -shape_ls_spacing 2e-4.
    scan = P("scan")
    run(ctgen, ["-output", scan, "-ctgen_nlump", 1, "-ctgen_nstick", 0, "-ctgen_voxel", 8e-5, "-ctgen_dmin", 0.004, "-ctgen_dmax", 0.004, "-ctgen_seed", 1])
    ctlib = P("ctlib.h5")
    _, out = run(reefct, ["-input", scan + ".json", "-scheme", "filled", "-ct_library", ctlib, "-morph_pores", 0, "-morph_roundness", 0])
    with h5py.File(ctlib, "r") as f:
        sp = float(f["p0001"].attrs["spacing"])
    check("N14: reef-ct makes the 2-voxel grid (160 um) and says why", abs(sp - 1.6e-4) < 1e-12 and "not a whole number of 8e-05 m voxels" in out, f"spacing {sp}")
    rc, out = run(ex3, ["-shape_library", ctlib, "-shape_library_as", "ls", "-shape_ls_spacing", 2e-4, "-shape_ls_nodes", 200, "-contact_type", "feng", "-contact_kn", 2e3,
                        "-n_particles", 2, "-steps", 2, "-dt", 1e-6, "-dt_quiet"], check=False)
    check("N14: -shape_ls_spacing 2e-4 on that library is accepted", rc == 0 and "deposited 2 grains" in out, out[-600:])
finish()
