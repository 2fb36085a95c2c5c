"""SH particles in the ex1 contact test (linear law, slope must be -contact_kn),
SH against LS for the same ellipsoid, and the stretched elongated particle
against a wall; plus reef-shfit on a mesh with an HDF5 round trip."""
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tutorials"))
from reeftest import summary, close, check, finish, run  # noqa: E402

exe, case = sys.argv[1], sys.argv[2]
opts = os.path.join(os.path.dirname(__file__), "..", "..", "..", "share", "options")
kn = 2.5e5
# The deepest-node depth: these check that a curved contact's force follows kn times the
# geometric overlap (the default smooth depth, made for faces, is within about 5 % of kn on a
# curved contact that only a few nodes touch; docs/contact.md "Normal force").
law = ["-contact_type", "linear", "-contact_kn", kn, "-push_depth", 0.04, "-push_speed", 0.01, "-contact_point_depth", "deepest"]
if case == "sphere_particle":
    s = summary(exe, law + ["-options_file", os.path.join(opts, "sh_sphere.opts"), "-push_target", "particle"])
    close("SH sphere pair stiffness = kn", s["stiffness_fit"], kn, rtol=0.05)
    close("max force = kn * max overlap", s["max_force"], kn * s["max_overlap"], rtol=0.05)
elif case == "sh_vs_ls":
    ell = ["-push_target", "particle", "-push_axis", "x"]
    a = summary(exe, law + ell + ["-shape_type", "sh", "-shape_sh_from", "ellipsoid", "-shape_sh_axes", "0.005,0.004,0.003", "-shape_sh_nodes", 3000])
    b = summary(exe, law + ell + ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.005,0.004,0.003", "-shape_ls_nodes", 3000])
    close("SH and LS max force", a["max_force"], b["max_force"], rtol=0.03)
    close("SH and LS stiffness", a["stiffness_fit"], b["stiffness_fit"], rtol=0.03)
elif case == "stick_wall":
    for ax in ("x", "z"):
        s = summary(exe, law + ["-options_file", os.path.join(opts, "sh_stick.opts"), "-push_target", "wall", "-push_axis", ax])
        close(f"stretched stick on a wall along {ax}: stiffness = kn", s["stiffness_fit"], kn, rtol=0.05)
        close(f"stretched stick along {ax}: r2", s["r2"], 1.0, atol=1e-3)
elif case == "shfit_mesh":
    # A lat-long mesh of the ellipsoid (3, 2, 1.5) mm; reef-shfit must reproduce the mesh's
    # own volume and area (divergence theorem) and write a library that reads back.
    a, b, c = 3.0, 2.0, 1.5
    nt, npp = 60, 120
    with tempfile.TemporaryDirectory() as d:
        obj = os.path.join(d, "e.obj")
        with open(obj, "w") as f:
            f.write(f"v 0 0 {c}\n")
            for i in range(1, nt):
                th = math.pi * i / nt
                for j in range(npp):
                    ph = 2 * math.pi * j / npp
                    f.write(f"v {a*math.sin(th)*math.cos(ph)} {b*math.sin(th)*math.sin(ph)} {c*math.cos(th)}\n")
            f.write(f"v 0 0 {-c}\n")
            idx = lambda i, j: 2 + (i - 1) * npp + (j % npp)  # noqa: E731
            last = 2 + (nt - 1) * npp
            for j in range(npp):
                f.write(f"f 1 {idx(1, j)} {idx(1, j + 1)}\n")
                f.write(f"f {last} {idx(nt - 1, j + 1)} {idx(nt - 1, j)}\n")
            for i in range(1, nt - 1):
                for j in range(npp):
                    f.write(f"f {idx(i, j)} {idx(i + 1, j)} {idx(i + 1, j + 1)}\nf {idx(i, j)} {idx(i + 1, j + 1)} {idx(i, j + 1)}\n")
        h5, csv = os.path.join(d, "lib.h5"), os.path.join(d, "c.csv")
        s = summary(exe, ["-shape_sh_from", "mesh", "-shape_sh_file", obj, "-shape_sh_scale", 1e-3, "-shape_sh_degree", 12,
                          "-shape_sh_name", "ell", "-o", h5, "-csv", csv, "-shape_sh_nodes", 500])
        close("volume = mesh volume", s["volume"], s["volume_ref"], rtol=5e-3)
        close("area = mesh area", s["surface_area"], s["area_ref"], rtol=1e-2)
        check("files written", os.path.exists(h5) and os.path.exists(csv))
        for src in (["-shape_sh_file", h5, "-shape_sh_name", "ell"], ["-shape_sh_file", csv]):
            r = summary(exe, ["-shape_sh_from", "file", "-shape_sh_nodes", 200] + src)
            close(f"read back {os.path.basename(src[1])}: volume", r["volume"], s["volume"], rtol=1e-10)
        # Wrong values are errors that name the option and what is valid.
        code, out = run(exe, ["-shape_sh_from", "mesh"], check=False)
        check("missing -shape_sh_file is an error naming it", code != 0 and "-shape_sh_file" in out)
        code, out = run(exe, ["-shape_sh_shrink", "2"], check=False)
        check("bad -shape_sh_shrink is an error naming the valid range", code != 0 and "(0, 1]" in out)
else:
    raise SystemExit(f"unknown case {case}")
finish()
