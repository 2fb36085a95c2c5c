#!/usr/bin/python3
"""The paper's Figs. 25-27 (section 5.3.3) from one ex5 run (docs/paper-figures.md):

  PREFIX_fig25_speed.png   mean grain speed against time through fill, relax and collapse
                           (from the -collapse_speed CSV; log speed axis, phases shaded)
  PREFIX_fig26_axes.png    spherical histograms of the grains' major axes at the gate's
                           opening and at the end (from /fabric of the HDF5 output), with
                           their mean elevation above the horizontal
  PREFIX_fig27_forces.png  the contact force network at the end (from /contacts_final):
                           segments between contacting centres in the x-z plane, width
                           proportional to |f|, strong (|f| > <f>) dark and weak light, and
                           the distribution of f/<f> with the exponential reference

and prints one JSON line of the numbers drawn (keys in docs/paper-figures.md). Notes and
the names of the files written go to stderr, so stdout is that line alone.

usage: plot_paper_figures.py RUN.h5 [--speed SPEED.csv] [--out PREFIX]
       RUN.h5     ex5's -output_file (it holds /contacts_final and, for grains with a
                  major axis, /fabric)
       --speed    ex5's -collapse_speed CSV (t,phase,mean_speed); without it no Fig. 25
       --out      prefix of the PNGs (default: RUN without .h5)
Without /fabric (spheres, or a run of a build before /fabric existed) Fig. 26 is left out
with a note; a missing file, a missing /contacts_final or a bad speed CSV is an error
(exit 2) that names the file, what is missing and the ex5 option that writes it.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

PROG = "plot_paper_figures.py"
RANDOM_ELEVATION = math.degrees(math.pi / 2 - 1)  # mean of asin(|z|) for isotropic axes: 32.70 deg


class InputError(Exception):
    pass


def note(msg):
    sys.stderr.write(f"{PROG}: {msg}\n")


# ---------------------------------------------------------------- reading

def read_run(path):
    """The contact network and the major axes of RUN.h5 as numpy arrays."""
    import h5py
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file (ex5 writes its HDF5 output with -output_file {path})")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise InputError(f"{path}: not a readable HDF5 file ({e}); give ex5's -output_file")
    with f:
        if "contacts_final" not in f:
            raise InputError(f"{path} has no group /contacts_final (Fig. 27): ex5 writes it into its -output_file at the end of the "
                             "collapse, unless -collapse_contacts 0 is given or the run stopped before the end")
        g = f["contacts_final"]
        c = {"pairs": int(g.attrs.get("pairs", 0)), "wall_contacts": int(g.attrs.get("wall_contacts", 0)),
             "time": float(g.attrs.get("time", float("nan")))}
        if c["pairs"] > 0:
            for k in ("x_a", "x_b", "force"):
                if k not in g:
                    raise InputError(f"{path}: /contacts_final holds {c['pairs']} pairs but no dataset {k} (a damaged -output_file)")
            c["x_a"], c["x_b"], c["force"] = (np.asarray(g[k][...], dtype=float).reshape(-1, 3) for k in ("x_a", "x_b", "force"))
            if "normal" in g:
                c["normal"] = np.asarray(g["normal"][...], dtype=float).reshape(-1, 3)
        fab = None
        if "fabric" in f:
            h = f["fabric"]
            fab = {k: np.asarray(h[k + "_axes"][...], dtype=float).reshape(-1, 3) if k + "_axes" in h else np.zeros((0, 3))
                   for k in ("initial", "final")}
    return c, fab


def read_speed(path):
    """t (s after the gate opened), phase names and mean speeds of the -collapse_speed CSV."""
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file (ex5 writes the speed history with -collapse_speed {path})")
    with open(path) as fh:
        head = fh.readline().strip().split(",")
        rows = [line.strip().split(",") for line in fh if line.strip()]
    want = {"t", "phase"}
    vcol = "mean_speed" if "mean_speed" in head else "speed" if "speed" in head else None
    if not want <= set(head) or vcol is None:
        raise InputError(f"{path}: not a -collapse_speed CSV (header {','.join(head)}; expected t,phase,mean_speed)")
    it, ip, iv = head.index("t"), head.index("phase"), head.index(vcol)
    if not rows:
        raise InputError(f"{path}: no speed samples (ex5 -collapse_speed writes one every -collapse_sample_interval steps)")
    try:
        t = np.array([float(r[it]) for r in rows])
        v = np.array([float(r[iv]) for r in rows])
    except (IndexError, ValueError) as e:
        raise InputError(f"{path}: a malformed row ({e}); expected t,phase,mean_speed as ex5 -collapse_speed writes it")
    return t, [r[ip] for r in rows], v


# ---------------------------------------------------------------- numbers

def force_numbers(c):
    """Mean force, strong fraction and the share of the force that strong contacts carry."""
    if c["pairs"] == 0:
        return {"contacts": 0, "wall_contacts": c["wall_contacts"], "time": c["time"]}, None
    f = np.linalg.norm(c["force"], axis=1)
    fm = float(f.mean())
    strong = f > fm
    return {"contacts": int(len(f)), "wall_contacts": c["wall_contacts"], "time": c["time"], "force_sum": float(f.sum()),
            "mean_force": fm, "max_force_ratio": float(f.max() / fm) if fm > 0 else 0.0,
            "strong_fraction": float(strong.mean()),
            "strong_force_share": float(f[strong].sum() / f.sum()) if f.sum() > 0 else 0.0,
            # the share of pairs whose force on B points towards A (a dashpot pulling: the laws do not clip F_n at 0)
            "tensile_fraction": float(((c["force"] * c["normal"]).sum(axis=1) < 0).mean()) if "normal" in c else None}, f


def elevation(d):
    """Mean angle (deg) of the axes above the horizontal; axes have no sign."""
    return float(np.degrees(np.arcsin(np.minimum(np.abs(d[:, 2]), 1.0))).mean()) if len(d) else None


def speed_numbers(t, ph, v):
    out = {"samples": int(len(t))}
    for name in ("fill", "relax", "collapse"):
        k = np.array([p == name for p in ph])
        if k.any():
            out[name] = [float(t[k].min()), float(t[k].max())]
    k = np.array([p == "collapse" for p in ph])
    if k.any():
        out["collapse_peak_speed"] = float(v[k].max())
        out["collapse_peak_t"] = float(t[k][np.argmax(v[k])])
        out["final_speed"] = float(v[k][-1])
    return out


# ---------------------------------------------------------------- figures

def fig25(t, ph, v, path, plt):
    fig, ax = plt.subplots(figsize=(7.5, 3.4))
    shades = {"fill": ("tab:blue", "packing"), "relax": ("tab:green", "equilibrium"), "collapse": ("tab:red", "collapse")}
    vpos = np.maximum(v, 1e-8)
    for name, (col, label) in shades.items():
        k = np.array([p == name for p in ph])
        if not k.any():
            continue
        lo, hi = t[k].min(), t[k].max()
        ax.axvspan(lo, hi, color=col, alpha=0.10, lw=0)
        ax.semilogy(t[k], vpos[k], "-", lw=0.7, color=col, label=f"{label} ({name})")
        if hi - lo > 0.15 * (t.max() - t.min()):
            ax.text(0.5 * (lo + hi), 1.0, label, transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=8, color=col)
        else:  # a short phase: its name upright inside its band
            ax.text(0.5 * (lo + hi), 0.97, label, transform=ax.get_xaxis_transform(), ha="center", va="top", rotation=90, fontsize=7, color=col)
    ax.axvline(0, color="gray", lw=0.6)
    ax.set_xlabel("t - t_gate (s)")
    ax.set_ylabel("mean grain speed (m/s)")
    ax.set_xlim(t.min(), t.max())
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


NZ, NPHI = 5, 16  # equal-area bins of the upper hemisphere: bands of equal dz, sectors of equal azimuth


def hemisphere_histogram(d):
    """Frequencies per bin (NZ x NPHI) of the axes folded onto z >= 0, relative to isotropic (1 = uniform)."""
    d = np.where(d[:, 2:3] < 0, -d, d)
    iz = np.minimum((d[:, 2] * NZ).astype(int), NZ - 1)
    ip = np.minimum(((np.arctan2(d[:, 1], d[:, 0]) % (2 * np.pi)) / (2 * np.pi) * NPHI).astype(int), NPHI - 1)
    h = np.zeros((NZ, NPHI))
    np.add.at(h, (iz, ip), 1.0)
    return h / (len(d) / (NZ * NPHI))


def sphere_surface(h):
    """The histogram as a closed surface: a vertex at the centre of every bin, mirrored through
    the centre (n and -n are one axis), the poles the mean of the top band; radius = frequency."""
    zc = (np.arange(NZ) + 0.5) / NZ
    pc = 2 * np.pi * (np.arange(NPHI) + 0.5) / NPHI
    half = NPHI // 2
    rows_z = np.concatenate([[1.0], zc[::-1], -zc, [-1.0]])
    vals = [np.full(NPHI, h[-1].mean())] + [h[i] for i in range(NZ - 1, -1, -1)] + [np.roll(h[i], -half) for i in range(NZ)] + [np.full(NPHI, h[-1].mean())]
    V = np.array(vals)
    V = np.concatenate([V, V[:, :1]], axis=1)  # the seam at phi = 2 pi
    P = np.concatenate([pc, pc[:1] + 2 * np.pi])
    Z, PH = np.meshgrid(rows_z, P, indexing="ij")
    rho = np.sqrt(np.maximum(0.0, 1 - Z * Z))
    return V * rho * np.cos(PH), V * rho * np.sin(PH), V * Z, V


def fig26(fab, path, plt):
    hs = {k: hemisphere_histogram(fab[k]) for k in ("initial", "final") if len(fab[k])}
    rmax = max(h.max() for h in hs.values())
    cmap = plt.get_cmap("viridis")
    fig = plt.figure(figsize=(9, 4.6))
    for n, (k, title) in enumerate((("initial", "initial packing (gate opening)"), ("final", "end of collapse"))):
        ax = fig.add_subplot(1, 2, n + 1, projection="3d")
        if k not in hs:
            ax.set_title(f"{title}: no axes")
            continue
        X, Y, Z, V = sphere_surface(hs[k])
        ax.plot_surface(X, Y, Z, facecolors=cmap(V / rmax), rstride=1, cstride=1, linewidth=0.2, edgecolor=(0, 0, 0, 0.25), shade=False)
        a = np.linspace(0, 2 * np.pi, 90)  # the isotropic level (frequency 1) in the three planes
        for xs, ys, zs in ((np.cos(a), np.sin(a), 0 * a), (np.cos(a), 0 * a, np.sin(a)), (0 * a, np.cos(a), np.sin(a))):
            ax.plot(xs, ys, zs, color="k", lw=0.5, ls=":")
        ax.set_xlim(-rmax, rmax), ax.set_ylim(-rmax, rmax), ax.set_zlim(-rmax, rmax)
        ax.set_box_aspect((1, 1, 1), zoom=1.25)
        ax.view_init(elev=15, azim=-60)
        ax.set_xlabel("x (flow)", fontsize=7), ax.set_ylabel("y", fontsize=7), ax.set_zlabel("z (up)", fontsize=7)
        ax.tick_params(labelsize=6)
        ax.set_title(f"{title}\n{len(fab[k])} axes, mean elevation {elevation(fab[k]):.1f}° (isotropic {RANDOM_ELEVATION:.1f}°)", fontsize=8)
    fig.text(0.5, 0.02, f"radius = frequency of the major axis per equal-area bin relative to isotropic ({NZ} bands × {NPHI} sectors "
             f"per hemisphere, mirrored); dotted: isotropic (1); largest {rmax:.2f}", ha="center", fontsize=7)
    fig.savefig(path, dpi=100)
    plt.close(fig)


LW_MEAN, LW_CAP = 0.9, 5.0  # line width (pt) of a contact at the mean force (up to 1500 pairs); widths stop growing at LW_CAP <f>


def fig27(c, f, nums, path, plt):
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    fm = nums["mean_force"]
    strong = f > fm
    seg = np.stack([c["x_a"][:, [0, 2]], c["x_b"][:, [0, 2]]], axis=1)
    lw_mean = LW_MEAN * min(1.0, math.sqrt(1500.0 / len(f)))  # thinner lines for a dense network
    lw = np.minimum(lw_mean * f / fm, lw_mean * LW_CAP)  # proportional to |f|, capped at LW_CAP <f>
    lo, hi = seg.reshape(-1, 2).min(axis=0), seg.reshape(-1, 2).max(axis=0)
    span = hi - lo
    wide = 6.0 * max(0.6, min(2.5, span[0] / max(span[1], 1e-12)) / 2.5)
    ratio = max(span[0], 1e-12) / max(span[1], 1e-12)
    fig = plt.figure(figsize=(wide + 3.6, max(3.4, min(5.0, 0.85 * wide / ratio + 1.9))))
    gs = fig.add_gridspec(1, 2, width_ratios=[wide, 3.0])
    ax = fig.add_subplot(gs[0])
    weak_c, strong_c = "#8fbcdb", "#08306b"
    ax.add_collection(LineCollection(seg[~strong], linewidths=lw[~strong], colors=weak_c))
    ax.add_collection(LineCollection(seg[strong], linewidths=lw[strong], colors=strong_c))
    pad = 0.03 * span.max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(max(0.0, lo[1] - pad) if lo[1] >= 0 else lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.legend(handles=[Line2D([], [], color=weak_c, lw=lw_mean * 0.5, label=f"weak |f| ≤ <f> ({(~strong).sum()})"),
                       Line2D([], [], color=strong_c, lw=lw_mean * 2, label=f"strong |f| > <f> ({strong.sum()})")], fontsize=7, loc="upper right")
    fig.suptitle(f"contact forces at t = {c['time']:.3f} s (end of collapse): {len(f)} grain pairs, {c['wall_contacts']} wall contacts "
                 f"(not drawn), <f> = {fm:.3g} N\n"
                 f"width ∝ |f| ({lw_mean:.2g} pt at <f>, capped at {LW_CAP:g} <f>); strong: {100 * nums['strong_fraction']:.0f} % "
                 f"of the contacts carry {100 * nums['strong_force_share']:.0f} % of the force", fontsize=8)
    bx = fig.add_subplot(gs[1])
    x = f / fm
    pos = x[x > 0]
    edges = np.logspace(math.log10(max(pos.min(), 1e-3)), math.log10(pos.max()), 25) if len(pos) > 1 else np.array([0.5, 2.0])
    dens, _ = np.histogram(pos, bins=edges)
    dens = dens / (len(x) * np.diff(edges))
    mid = np.sqrt(edges[1:] * edges[:-1])
    k = dens > 0
    bx.loglog(mid[k], dens[k], "o", ms=3.5, color="#08306b", label="ReefDEM")
    xr = np.logspace(math.log10(edges[0]), math.log10(edges[-1]), 100)
    bx.loglog(xr, np.exp(-xr), "k--", lw=0.9, label="exp(−f/<f>)")
    bx.axvline(1.0, color="gray", lw=0.5)
    bx.set_xlabel("f / <f>")
    bx.set_ylabel("probability density")
    bx.set_ylim(max(dens[k].min() / 3, 1e-5) if k.any() else 1e-5, 3 * max(dens.max(), 1.0))
    bx.legend(fontsize=7)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------- main

def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description="The paper's Figs. 25-27 from an ex5 run (docs/paper-figures.md).")
    ap.add_argument("run", metavar="RUN.h5", help="ex5's -output_file")
    ap.add_argument("--speed", metavar="SPEED.csv", help="ex5's -collapse_speed CSV (Fig. 25)")
    ap.add_argument("--out", metavar="PREFIX", help="prefix of the PNGs (default: RUN without .h5)")
    a = ap.parse_args(argv)
    prefix = a.out or (a.run[:-3] if a.run.endswith(".h5") else a.run)
    try:  # every input read and checked before anything is drawn
        c, fab = read_run(a.run)
        sp = read_speed(a.speed) if a.speed else None
        folder = os.path.dirname(prefix)
        if folder and not os.path.isdir(folder):
            raise InputError(f"--out {prefix}: the folder {folder} does not exist")
    except InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return 2
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = {"file": a.run}
    figures = []
    if sp is not None:
        out["speed"] = speed_numbers(*sp)
        figures.append(prefix + "_fig25_speed.png")
        fig25(*sp, figures[-1], plt)
    else:
        note("no --speed CSV given: Fig. 25 left out (ex5 writes it with -collapse_speed FILE.csv)")
    if fab is not None and (len(fab["initial"]) or len(fab["final"])):
        for k in ("initial", "final"):
            out[f"grains_{k}"] = int(len(fab[k]))
            out[f"elevation_{k}"] = elevation(fab[k])
        out["elevation_isotropic"] = RANDOM_ELEVATION
        figures.append(prefix + "_fig26_axes.png")
        fig26(fab, figures[-1], plt)
    else:
        note(f"{a.run} has no /fabric (the major axes; ex5 writes them with the contacts for grains that have a major axis, "
             "not for spheres, and builds before /fabric did not): Fig. 26 left out")
    nums, f = force_numbers(c)
    out.update(nums)
    if f is not None and nums["mean_force"] > 0:
        figures.append(prefix + "_fig27_forces.png")
        fig27(c, f, nums, figures[-1], plt)
    else:
        note(f"{a.run}: /contacts_final holds no grain pair in contact with a force: Fig. 27 left out")
    out["figures"] = figures
    for p in figures:
        note(f"wrote {p}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
