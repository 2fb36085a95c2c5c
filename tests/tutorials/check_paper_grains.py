"""The paper's two grain populations (scripts/paper-grains) and their picture
(scripts/plot_populations.py), small: 5 lumps and 7 sticks at 0.3 mm voxels, 30 RF-SH grains
each. Checks: each CT library holds one ct template per scanned grain, with its voids
(porosity > 0), an SH fit of degree 10 and its morphology; the sticks are sticks and the lumps
lumps by the paper's ranges (a_yx < 0.5 against > 0.5, Fig. 16); the RF-SH libraries hold the
asked number of rfsh grains with sizes inside the scan's range; a second run makes nothing
again; the figure script's means are the libraries' own (weighted by draw weight) and its
PNG a real picture; reduced-stick.opts is reduced-lump.opts but for the grains and dt. Bad input:
a grain count that is not a number, a library without morphology, a file that is not a
library, one that does not exist: each refused, naming what is wrong.

usage: check_paper_grains.py BINDIR SOURCE_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from figtest import png_ok  # noqa: E402
from reeftest import ENV, check, close, finish  # noqa: E402

B, src = os.path.abspath(sys.argv[1]), sys.argv[2]
script = os.path.join(src, "scripts", "paper-grains")
plot = os.path.join(src, "scripts", "plot_populations.py")
SMALL = dict(NLUMP="5", NSTICK="7", NRFSH="30", VOXEL="3e-4", BIN=B)


def grains(out, **env):
    p = subprocess.run([script, out], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=dict(ENV, **env), timeout=900)
    return p.returncode, p.stdout


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def groups(path):
    with h5py.File(path, "r") as f:
        return {n: dict(f[n].attrs) | {"_sh": "sh_coeffs" in f[n], "_degree": int(f[n]["sh_coeffs"].attrs["degree"]) if "sh_coeffs" in f[n] else -1}
                for n in f if isinstance(f[n], h5py.Group)}


with tempfile.TemporaryDirectory() as d:
    out = os.path.join(d, "grains")
    rc, log = grains(out, **SMALL)
    check("paper-grains ran", rc == 0, log[-3000:] if rc else "")
    libs = {p: os.path.join(out, p + ".h5") for p in ("lumps", "sticks", "lumps-rfsh", "sticks-rfsh")}
    for p, path in libs.items():
        check(f"{p}.h5 written", os.path.exists(path))
    if all(os.path.exists(p) for p in libs.values()):
        G = {p: groups(path) for p, path in libs.items()}
        for pop, n in (("lumps", 5), ("sticks", 7)):
            g = G[pop]
            check(f"{pop}: one template per scanned grain", len(g) == n, str(len(g)))
            check(f"{pop}: every template from the scan (provenance ct, type ls)",
                  all(text(a["provenance"]) == "ct" and text(a["type"]) == "ls" for a in g.values()))
            # reef-ct fits SH only to a grain that is star-shaped about its centroid (about four sticks in five).
            fitted = [a for a in g.values() if a["_sh"]]
            check(f"{pop}: SH fits of degree 10 beside the level sets ({'every grain' if pop == 'lumps' else 'half the grains or more'})",
                  all(a["_degree"] == 10 for a in fitted) and len(fitted) >= (n if pop == "lumps" else (n + 1) // 2), f"{len(fitted)} of {n}")
            r = json.load(open(os.path.join(out, pop + "-rfsh.json")))
            check(f"{pop}: RF-SH drew from every fitted grain", r.get("n_source") == len(fitted), f"{r.get('n_source')} against {len(fitted)}")
            por = [float(a["porosity"]) for a in g.values()]
            check(f"{pop}: voids kept (internal porosity > 0 for every grain)", min(por) > 0, f"{min(por):.3f}..{max(por):.3f}")
            d_eq = [float(a["equivalent_diameter"]) for a in g.values()]
            check(f"{pop}: sizes 7-11 mm (within a voxel)", 0.0067 < min(d_eq) and max(d_eq) < 0.0113, f"{min(d_eq):.4f}..{max(d_eq):.4f}")
            check(f"{pop}: histograms drawn", png_ok(os.path.join(out, f"{pop}_histograms.png")))
        ayx = {p: [float(a["a_yx"]) for a in G[p].values()] for p in ("lumps", "sticks")}
        check("lumps are lumps: a_yx > 0.5 (Fig. 16)", min(ayx["lumps"]) > 0.5, f"min {min(ayx['lumps']):.3f}")
        check("sticks are sticks: a_yx < 0.5 (Fig. 16)", max(ayx["sticks"]) < 0.5, f"max {max(ayx['sticks']):.3f}")
        for pop in ("lumps-rfsh", "sticks-rfsh"):
            g = G[pop]
            check(f"{pop}: 30 virtual grains (provenance rfsh, type sh)", len(g) == 30 and all(text(a["provenance"]) == "rfsh" and text(a["type"]) == "sh" for a in g.values()), str(len(g)))
            src_d = [float(a["equivalent_diameter"]) for a in G[pop.split("-")[0]].values()]
            d_eq = [float(a["equivalent_diameter"]) for a in g.values()]
            check(f"{pop}: sizes within 20 % of the scan's range", 0.8 * min(src_d) < min(d_eq) and max(d_eq) < 1.2 * max(src_d),
                  f"{min(d_eq):.4f}..{max(d_eq):.4f} against {min(src_d):.4f}..{max(src_d):.4f}")
            s = json.load(open(os.path.join(out, pop + ".json")))
            check(f"{pop}.json: KS checks written", s.get("n_generated") == 30 and "a_yx" in s.get("ks", {}), str(list(s)[:8]))
        ayx_r = [float(a["a_yx"]) for a in G["sticks-rfsh"].values()]
        check("virtual sticks stay sticks (mean a_yx < 0.5)", np.mean(ayx_r) < 0.5, f"{np.mean(ayx_r):.3f}")

        # A second run keeps every library as it is.
        before = {p: os.stat(path).st_mtime_ns for p, path in libs.items()}
        rc, log2 = grains(out, **SMALL)
        check("second run: nothing made again", rc == 0 and before == {p: os.stat(path).st_mtime_ns for p, path in libs.items()}
              and ".h5 in " not in log2, log2[-800:])

        # The figure script: means weighted by draw weight, straight from the libraries.
        png, js = os.path.join(d, "pop.png"), os.path.join(d, "pop.json")
        p = subprocess.run([sys.executable, plot, libs["lumps"] + ":lumps", libs["sticks"] + ":sticks", libs["sticks-rfsh"], "--out", png, "--json", js],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV, timeout=300)
        check("plot_populations ran", p.returncode == 0, p.stderr[-1500:])
        if p.returncode == 0:
            rep = json.load(open(js))
            check("one entry per library, labelled", sorted(rep) == ["lumps", "sticks", "sticks-rfsh"], str(sorted(rep)))
            for lab, pop in (("lumps", "lumps"), ("sticks", "sticks"), ("sticks-rfsh", "sticks-rfsh")):
                g = G[pop]
                w = np.array([float(a.get("weight", 1)) for a in g.values()])
                for k in ("equivalent_diameter", "a_yx", "sphericity"):
                    v = np.array([float(a[k]) for a in g.values()])
                    close(f"{lab}: mean {k}", rep[lab][k]["mean"], float(np.average(v, weights=w)), rtol=1e-12)
                check(f"{lab}: grain count", rep[lab]["grains"] == len(g))
            check("populations PNG is a picture", png_ok(png))

        # Bad input: a library without morphology, a file that is not a library, one that is missing.
        bare = os.path.join(d, "bare.h5")
        with h5py.File(libs["lumps"], "r") as f, h5py.File(bare, "w") as g:
            for k, v in f.attrs.items():
                g.attrs[k] = v
            for n in f:
                f.copy(n, g)
            first = sorted(n for n in g)[0]
            del g[first].attrs["a_yx"]
        notlib = os.path.join(d, "notlib.h5")
        with h5py.File(notlib, "w") as g:
            g.create_group("x")
        for name, arg, want in (("without morphology", bare, [bare, first, "a_yx"]), ("not a library", notlib, [notlib, "shape library"]),
                                ("missing", os.path.join(d, "none.h5"), ["none.h5", "does not exist"])):
            p = subprocess.run([sys.executable, plot, arg, "--out", os.path.join(d, "x.png")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
            check(f"plot_populations refuses a library {name}, naming it", p.returncode != 0 and all(w in p.stderr for w in want), p.stderr[-400:])

    rc, log = grains(os.path.join(d, "bad"), **dict(SMALL, NSTICK="many"))
    check("paper-grains refuses NSTICK=many, naming it", rc != 0 and "NSTICK" in log and "many" in log, log[-400:])

# reduced-stick.opts is reduced-lump.opts with the stick library.
opts = os.path.join(src, "share", "options", "collapse")
lines = lambda n: [l.split() for l in open(os.path.join(opts, n)).read().splitlines() if l.strip() and not l.startswith("#")]  # noqa: E731
lump, stick = lines("reduced-lump.opts"), lines("reduced-stick.opts")
check("reduced-stick.opts = reduced-lump.opts + the stick library, at dt 6e-6 s", [l for l in stick if l[0] not in ("-shape_library", "-dt")] == [l for l in lump if l[0] != "-dt"]
      and ["-shape_library", "build/paper-grains/sticks.h5"] in stick and ["-dt", "6e-6"] in stick, str([l for l in stick if l not in lump]))
finish()
