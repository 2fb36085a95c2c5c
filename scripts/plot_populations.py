#!/usr/bin/python3
"""The grain populations of shape libraries side by side (paper Figs. 15-18, both populations).

  scripts/plot_populations.py LIB.h5[:LABEL] [LIB.h5[:LABEL] ...] [--out FILE.png] [--json FILE.json]

Each library (reef-ct -ct_library, reef-rfsh -o, docs/shape-library.md) is one population: the
per-grain morphology attributes of its groups (equivalent_diameter, a_yx, a_zx, sphericity,
roundness, and porosity where the grains keep their voids) drawn as cumulative distributions,
one curve per library, weighted by each group's draw weight as a run draws them. Prints (and
with --json writes) per library the grain count and the weighted mean and standard deviation
of each descriptor, so a caption or a test can quote them.

A library without the morphology a panel needs is refused with the file, the group and the
missing attribute named (reef-ct writes it unless -ct_morph_descriptors 0; reef-rfsh always).
"""
import argparse
import json
import os
import sys

import numpy as np

KEYS = [("equivalent_diameter", "equivalent diameter (mm)", 1e3), ("a_yx", "$a_{yx}$", 1), ("a_zx", "$a_{zx}$", 1),
        ("sphericity", "sphericity S", 1), ("roundness", "roundness R", 1)]
REQUIRED = ["equivalent_diameter", "a_yx", "a_zx", "sphericity"]


def read_library(path):
    """{descriptor: values}, weights; SystemExit naming the file and group when something is missing."""
    import h5py
    if not os.path.exists(path):
        raise SystemExit(f"plot_populations: {path} does not exist")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise SystemExit(f"plot_populations: {path} is not an HDF5 file ({e})")
    with f:
        if f.attrs.get("format", b"") not in ("reefdem-shape-library", b"reefdem-shape-library"):
            raise SystemExit(f"plot_populations: {path} is not a ReefDEM shape library (no format attribute "
                             "'reefdem-shape-library'; make one with reef-ct -ct_library or reef-rfsh -o)")
        names = [k for k in f if isinstance(f[k], h5py.Group)]
        if not names:
            raise SystemExit(f"plot_populations: {path} holds no grain")
        vals = {k: [] for k, _, _ in KEYS + [("porosity", "", 1)]}
        w = []
        for n in sorted(names):
            a = f[n].attrs
            for k in REQUIRED:
                if k not in a:
                    raise SystemExit(f"plot_populations: {path}: grain {n} has no '{k}': the library holds no morphology "
                                     f"(needed: {', '.join(REQUIRED)}; reef-ct writes them unless -ct_morph_descriptors 0, reef-rfsh always)")
            for k in vals:
                v = float(a[k]) if k in a else float("nan")
                if k == "roundness" and v <= 0:
                    v = float("nan")  # reef-ct -morph_roundness 0 stores 0: not measured
                if k in REQUIRED and not np.isfinite(v):
                    raise SystemExit(f"plot_populations: {path}: grain {n} has a non-finite '{k}' ({v})")
                vals[k].append(v)
            w.append(float(a.get("weight", 1.0)))
    return {k: np.array(v) for k, v in vals.items()}, np.array(w)


def stats(v, w):
    ok = np.isfinite(v)
    if not ok.any():
        return None
    v, w = v[ok], w[ok]
    m = float(np.average(v, weights=w))
    return {"mean": m, "sd": float(np.sqrt(np.average((v - m) ** 2, weights=w))), "n": int(ok.sum())}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("libraries", nargs="+", help="LIB.h5 or LIB.h5:LABEL")
    ap.add_argument("--out", default="populations.png")
    ap.add_argument("--json")
    a = ap.parse_args()
    pops = []
    for spec in a.libraries:
        path, label = (spec.rsplit(":", 1) if ":" in spec and not os.path.exists(spec) else (spec, None))
        label = label or os.path.splitext(os.path.basename(path))[0]
        vals, w = read_library(path)
        pops.append((label, path, vals, w))
    report = {}
    for label, path, vals, w in pops:
        report[label] = {"library": path, "grains": int(len(w))}
        for k in vals:
            s = stats(vals[k], w)
            if s:
                report[label][k] = s
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # A descriptor no library measured (roundness off, no voids) gets no panel.
    keys = [k for k in KEYS + [("porosity", "internal porosity", 1)] if any(np.isfinite(v[k[0]]).any() for _, _, v, _ in pops)]
    fig, ax = plt.subplots(1, len(keys), figsize=(3.2 * len(keys), 3.2), sharey=True)
    for i, (label, _, vals, w) in enumerate(pops):
        for k, (key, lab, sc) in enumerate(keys):
            v, ww = vals[key] * sc, w
            ok = np.isfinite(v)
            if not ok.any():
                continue
            o = np.argsort(v[ok])
            cdf = np.cumsum(ww[ok][o]) / ww[ok].sum()
            ax[k].step(v[ok][o], cdf, where="post", color=f"C{i}", label=f"{label} ({ok.sum()})")
            ax[k].set_xlabel(lab)
    ax[0].set_ylabel("cumulative fraction (by draw weight)")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=120)
    plt.close(fig)
    text = json.dumps(report, indent=1)
    if a.json:
        with open(a.json + ".part", "w") as f:
            f.write(text)
        os.replace(a.json + ".part", a.json)
    print(text)


if __name__ == "__main__":
    sys.exit(main())
