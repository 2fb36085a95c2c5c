#!/usr/bin/python3
"""Pictures of a column collapse (ex5 -collapse_plot PREFIX): side views of the grains
with the free surface at each profile time (paper Figs. 21-23), the profiles with the
repose-angle fit, the mean grain speed against time (Fig. 25) and the major-axis fabric
at the initial packing and the end (Fig. 26).

usage: plot_collapse.py PREFIX      (reads PREFIX_*.csv / PREFIX_measures.json, writes PREFIX_*.png)
"""
import glob
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle


def read_csv(path):
    with open(path) as f:
        head = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    return head, rows


def profiles(prefix):
    head, rows = read_csv(prefix + "_profile.csv")
    out = {}
    for t, x, h in rows:
        out.setdefault(float(t), ([], []))
        out[float(t)][0].append(float(x))
        out[float(t)][1].append(float(h))
    return {t: (np.array(x), np.array(h)) for t, (x, h) in out.items()}


def main(prefix):
    m = json.load(open(prefix + "_measures.json"))
    prof = profiles(prefix)
    times = sorted(prof)
    xend = max(m["L_f"] * 1.15, m["L_i"] * 1.5)
    # Side views with the profile of the same time.
    for path in sorted(glob.glob(prefix + "_grains_t*.csv")):
        t = float(path[len(prefix + "_grains_t"):-4])
        _, rows = read_csv(path)
        a = np.array(rows, dtype=float).reshape(-1, 5)
        fig, ax = plt.subplots(figsize=(8, 3.2))
        circles = [Circle((x, z), r) for x, z, r in zip(a[:, 1], a[:, 3], a[:, 4])]
        pc = PatchCollection(circles, cmap="viridis", edgecolor="none")
        pc.set_array(a[:, 0])
        ax.add_collection(pc)
        near = min(times, key=lambda s: abs(s - t)) if times else None
        if near is not None:
            ax.step(prof[near][0], prof[near][1], where="mid", color="r", lw=1, label="profile h(x)")
        ax.set_xlim(0, xend)
        ax.set_ylim(0, 1.1 * max(m["H_i"], m["H_f"]))
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.set_title(f"t = {t:.2f} s after the gate opened ({len(a)} grains, colour: grain index)")
        fig.tight_layout()
        fig.savefig(f"{prefix}_side_t{t:.3f}.png", dpi=120)
        plt.close(fig)
    # Profiles and the fit.
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for t in times:
        ax.plot(prof[t][0], prof[t][1], lw=1, label=f"t = {t:.2f} s")
    th = math.radians(m["theta"])
    xs = np.array([m["x_crest"], m["L_f"]])
    ax.plot(xs, m["intercept"] - xs * math.tan(th), "k--", lw=1, label=f"repose fit {m['theta']:.1f}°")
    ax.axvline(m["L_i"], color="gray", lw=0.5)
    ax.set_xlim(0, xend)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("h (m)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(prefix + "_profiles.png", dpi=120)
    plt.close(fig)
    # Mean speed history.
    _, rows = read_csv(prefix + "_speed.csv")
    if rows:
        t = np.array([float(r[0]) for r in rows])
        v = np.array([float(r[2]) for r in rows])
        ph = [r[1] for r in rows]
        fig, ax = plt.subplots(figsize=(7, 3.2))
        for name, col in (("fill", "tab:blue"), ("relax", "tab:green"), ("collapse", "tab:red")):
            k = np.array([p == name for p in ph])
            if k.any():
                ax.semilogy(t[k], np.maximum(v[k], 1e-8), ".", ms=2, color=col, label=name)
        ax.axvline(0, color="gray", lw=0.5)
        ax.set_xlabel("t - t_gate (s)")
        ax.set_ylabel("mean grain speed (m/s)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(prefix + "_speed.png", dpi=120)
        plt.close(fig)
    # Fabric: elevation of the major axis and its azimuth in the horizontal plane.
    if os.path.exists(prefix + "_fabric.csv"):
        _, rows = read_csv(prefix + "_fabric.csv")
        fig = plt.figure(figsize=(8, 3.5))
        for k, phase in enumerate(("initial", "final")):
            d = np.array([[float(c) for c in r[1:]] for r in rows if r[0] == phase])
            if not len(d):
                continue
            az = np.arctan2(d[:, 1], d[:, 0])
            az = np.concatenate([az, az + np.pi])
            ax = fig.add_subplot(1, 2, k + 1, projection="polar")
            ax.hist(az, bins=36, color="tab:blue", alpha=0.7)
            el = np.degrees(np.arcsin(np.clip(np.abs(d[:, 2]), 0, 1)))
            ax.set_title(f"{phase}: azimuth of major axes\nmean elevation {el.mean():.1f}° (random: 32.7°)", fontsize=8)
        fig.tight_layout()
        fig.savefig(prefix + "_fabric.png", dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
