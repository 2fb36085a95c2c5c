#!/usr/bin/python3
"""Figures of docs/rfsh.md from reef-rfsh summaries (paper Figs. 14-18).

  plot_rfsh.py OUTDIR LABEL=SUMMARY.json [LABEL=SUMMARY.json ...] [--gallery SRC_MESH_DIR GEN_MESH_DIR NAME]

For each summary: CDFs source vs generated of equivalent diameter (Fig. 15), a_yx and a_zx
(Fig. 16), sphericity (Fig. 17) and roundness (Fig. 18), with the KS statistics in the legend;
the correlation matrices of the degree <= 3 coefficients (Fig. 14); the nearest-neighbour
distances in coefficient space. --gallery renders 6 source and 6 generated grains from STL files.
"""
import json
import os
import struct
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
runs, gallery = [], None
args = sys.argv[2:]
while args:
    a = args.pop(0)
    if a == "--gallery":
        gallery = (args.pop(0), args.pop(0), args.pop(0))
    else:
        label, path = a.split("=", 1)
        runs.append((label, json.load(open(path))))

keys = [("equivalent_diameter", "equivalent diameter (mm)", 1e3, "fig15"), ("a_yx", "$a_{yx}$", 1, "fig16"), ("a_zx", "$a_{zx}$", 1, "fig16"),
        ("sphericity", "sphericity", 1, "fig17"), ("roundness", "roundness", 1, "fig18")]


def cdf(ax, x, **kw):
    x = np.sort(np.asarray(x))
    ax.step(x, np.arange(1, len(x) + 1) / len(x), where="post", **kw)


fig, axes = plt.subplots(len(runs), 5, figsize=(17, 3.1 * len(runs)), squeeze=False)
for r, (label, s) in enumerate(runs):
    for c, (k, name, scale, _) in enumerate(keys):
        ax = axes[r][c]
        cdf(ax, [g[k] * scale for g in s["source"]], color="k", lw=1.6, label=f"source ({s['n_source']})")
        cdf(ax, [g[k] * scale for g in s["generated"]], color="tab:red", lw=1.2, label=f"RF-SH ({s['n_generated']})")
        ks = s["ks"][k]
        ax.set_title(f"{label}: KS D={ks['D']:.3f}, p={ks['p']:.2g}", fontsize=9)
        ax.set_xlabel(name)
        if c == 0:
            ax.set_ylabel("cumulative fraction")
        ax.legend(fontsize=7, loc="lower right")
fig.tight_layout()
fig.savefig(os.path.join(out, "rfsh_descriptors.png"), dpi=110)
print("wrote", os.path.join(out, "rfsh_descriptors.png"))

# Fig. 14: correlation of the degree <= 3 coefficients (normalised, canonical frame), source and generated.
fig, axes = plt.subplots(len(runs), 2, figsize=(9, 4.2 * len(runs)), squeeze=False)
names = [f"{n},{m}" for n in range(4) for m in range(-n, n + 1)]
for r, (label, s) in enumerate(runs):
    for c, which in enumerate(("source", "generated")):
        X = np.array(s["low_degree_vectors"][which])
        sd = X.std(axis=0)
        keep = sd > 1e-12 * sd.max()
        C = np.full((X.shape[1], X.shape[1]), np.nan)
        C[np.ix_(keep, keep)] = np.corrcoef(X[:, keep].T)
        im = axes[r][c].imshow(C, vmin=-1, vmax=1, cmap="RdBu_r")
        axes[r][c].set_xticks(range(len(names)))
        axes[r][c].set_xticklabels(names, rotation=90, fontsize=6)
        axes[r][c].set_yticks(range(len(names)))
        axes[r][c].set_yticklabels(names, fontsize=6)
        axes[r][c].set_title(f"{label}: {which} (n={X.shape[0]})", fontsize=9)
    fig.colorbar(im, ax=axes[r].tolist(), shrink=0.8)
fig.savefig(os.path.join(out, "rfsh_correlation.png"), dpi=110)
print("wrote", os.path.join(out, "rfsh_correlation.png"))

# Novelty: nearest source in coefficient space, generated vs the source's own.
fig, axes = plt.subplots(1, len(runs), figsize=(4.5 * len(runs), 3.2), squeeze=False)
for r, (label, s) in enumerate(runs):
    ax = axes[0][r]
    g, q = np.array(s["nearest"]["generated_to_source"]), np.array(s["nearest"]["source_to_source"])
    bins = np.linspace(0, max(g.max(), q.max()) * 1.05, 30)
    ax.hist(q, bins=bins, density=True, alpha=0.6, color="k", label="source to other source")
    ax.hist(g, bins=bins, density=True, alpha=0.6, color="tab:red", label="generated to nearest source")
    ax.set_title(f"{label}: min generated {g.min():.3f}", fontsize=9)
    ax.set_xlabel("distance of normalised coefficient vectors")
    ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(out, "rfsh_nearest.png"), dpi=110)
print("wrote", os.path.join(out, "rfsh_nearest.png"))


def read_stl(path):
    data = open(path, "rb").read()
    (nt,) = struct.unpack_from("<I", data, 80)
    rec = np.frombuffer(data, dtype=np.uint8, count=50 * nt, offset=84).reshape(nt, 50)
    return np.frombuffer(rec[:, 12:48].tobytes(), dtype="<f4").reshape(nt, 3, 3) * 1e3


if gallery:
    sdir, gdir, name = gallery
    files = [(sdir, sorted(os.listdir(sdir))[:6]), (gdir, sorted(os.listdir(gdir))[:6])]
    fig = plt.figure(figsize=(15, 5.4))
    for row, (d, fs) in enumerate(files):
        for c, f in enumerate(fs):
            ax = fig.add_subplot(2, 6, 6 * row + c + 1, projection="3d")
            t = read_stl(os.path.join(d, f))
            n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
            n /= np.linalg.norm(n, axis=1)[:, None] + 1e-30
            shade = 0.35 + 0.65 * np.clip(n @ np.array([0.4, -0.5, 0.77]), 0, 1)
            ax.add_collection3d(Poly3DCollection(t, facecolors=plt.cm.copper(shade), edgecolor="none"))
            lim = np.abs(t).max()
            for s_ in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
                s_(-lim, lim)
            ax.set_box_aspect((1, 1, 1))
            ax.set_axis_off()
            ax.set_title(("source " if row == 0 else "RF-SH ") + f.replace(".stl", ""), fontsize=8)
    fig.tight_layout()
    p = os.path.join(out, f"rfsh_gallery_{name}.png")
    fig.savefig(p, dpi=100)
    print("wrote", p)
