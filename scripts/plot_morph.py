#!/usr/bin/python3
"""Plots of a CT morphology report (reef-ct -ct_morph FILE.json, or ex4's morphology.json).

  scripts/plot_morph.py MORPH.json [--truth TRUTH.json] [--out docs/figures] [--prefix ct_]

Writes PNGs (matplotlib, Agg):
  <prefix>histograms.png       equivalent diameter, a_yx, a_zx, sphericity, roundness (paper Figs. 15-18 style)
  <prefix>porosity_resolution.png   mean internal porosity against LS resolution (paper Fig. 12)
  <prefix>volume_area_resolution.png  solid volume against LS resolution, relative to 40 um (paper Fig. 11)
  <prefix>pore_sizes.png       pore size distributions: pore bodies (count) and local thickness (volume) (paper Fig. 13)
With --truth (a reef-ctgen *_truth.json), particles are split into lump-like and stick-like.
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("morph")
    ap.add_argument("--truth")
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--prefix", default="ct_")
    a = ap.parse_args()
    m = json.load(open(a.morph))
    P = m["particles"]
    types = ["all"] * len(P)
    if a.truth:
        T = json.load(open(a.truth))["particles"]
        for i, p in enumerate(P):
            c = np.array(p["centroid"])
            t = min(T, key=lambda q: np.linalg.norm(np.array(q["centroid"]) - c))
            types[i] = t["type"]
    os.makedirs(a.out, exist_ok=True)
    groups = sorted(set(types))
    colors = {"lump": "tab:blue", "stick": "tab:orange", "all": "tab:gray"}

    keys = [("equivalent_diameter", "equivalent diameter (mm)", 1e3), ("a_yx", "$a_{yx}$", 1), ("a_zx", "$a_{zx}$", 1),
            ("sphericity", "sphericity S", 1), ("roundness", "roundness R", 1)]
    fig, ax = plt.subplots(1, len(keys), figsize=(16, 3.2))
    for k, (key, lab, sc) in enumerate(keys):
        for g in groups:
            v = [p[key] * sc for p, t in zip(P, types) if t == g]
            ax[k].hist(v, bins=8, alpha=0.6, color=colors.get(g), label=g)
        ax[k].set_xlabel(lab)
    ax[0].set_ylabel("particles")
    ax[-1].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, a.prefix + "histograms.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 3.6))
    fig2, ax2 = plt.subplots(figsize=(5, 3.6))
    for g in groups:
        curves = [p["porosity_curve"] for p, t in zip(P, types) if t == g and p.get("porosity_curve")]
        if not curves:
            continue
        h = np.array([c["spacing"] for c in curves[0]]) * 1e6
        por = np.array([[c["porosity"] for c in cu] for cu in curves])
        vol = np.array([[c["solid_volume"] / cu[0]["solid_volume"] for c in cu] for cu in curves])
        ax.errorbar(h, por.mean(0), yerr=por.std(0), marker="o", color=colors.get(g), label=g, capsize=3)
        ax2.plot(h, vol.mean(0), marker="o", color=colors.get(g), label=g)
    ax.set_xlabel("LS resolution (um)")
    ax.set_ylabel("mean internal porosity")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, a.prefix + "porosity_resolution.png"), dpi=120)
    ax2.set_xlabel("LS resolution (um)")
    ax2.set_ylabel("solid volume / solid volume at scan resolution")
    ax2.legend()
    fig2.tight_layout()
    fig2.savefig(os.path.join(a.out, a.prefix + "volume_area_resolution.png"), dpi=120)
    plt.close(fig)
    plt.close(fig2)

    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    for p, t in list(zip(P, types))[:6]:
        e = np.array(p.get("pore_size_edges", []))
        if len(e) < 2:
            continue
        c = 0.5 * (e[1:] + e[:-1]) * 1e6
        b = np.array(p["pore_bodies"], float)
        ax[0].plot(c, b / max(b.sum(), 1), marker=".", label="%d (%s)" % (p["label"], t))
        ax[1].plot(c, p["pore_volume_fraction"], marker=".", label="%d (%s)" % (p["label"], t))
    ax[0].axvspan(40, 240, color="0.9", zorder=0)
    ax[0].set_xlabel("pore body diameter (um)")
    ax[0].set_ylabel("fraction of pore bodies")
    ax[1].set_xlabel("local thickness (um)")
    ax[1].set_ylabel("fraction of pore volume")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, a.prefix + "pore_sizes.png"), dpi=120)
    plt.close(fig)
    print("wrote", ", ".join(a.prefix + s for s in ("histograms.png", "porosity_resolution.png", "volume_area_resolution.png", "pore_sizes.png")))


if __name__ == "__main__":
    main()
