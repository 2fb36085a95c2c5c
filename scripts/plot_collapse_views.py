#!/usr/bin/python3
"""The paper's Fig. 19 and Figs. 21-24 (section 5.3) from one ex5 run (docs/paper-figures.md):

  PREFIX_fig19.png          3-D views of the initial packing (the state at the gate's opening) and
                            of the deposit (the last snapshot), grains drawn as their surfaces,
                            coloured by their x at the gate so the mixing shows; H_i, L_i, H_f,
                            L_f and the repose line marked
  PREFIX_fig21_tT.png       one side view (x-z, seen from y < 0) per time after the gate: grains
                            as their projected surfaces, the free-surface profile of that time
                            (-collapse_profile) over them, the fitted repose line on the last one
  PREFIX_fig21_sides.png    those side views stacked in one panel figure (Figs. 21-23: the
                            same figure for a lump LS, stick LS or lump SH run)
  PREFIX_fig24_toe.png      the toe at the end, zoomed: the last 25 % of the runout L_f, heights
                            up to 3 mean grain diameters

and prints one JSON line of what it drew (keys in docs/paper-figures.md). Notes and the files
written go to stderr, so stdout is that line alone.

usage: plot_collapse_views.py RUN.h5 [--profile PROFILE.csv] [--times 0,0.2,0.4,0.6,1.0,end]
                              [--packing PACKING.h5] [--summary S.json] [--out PREFIX]
                              [--detail K] [--renderer auto|matplotlib|pvbatch]
       RUN.h5      ex5's -output_file: its snapshots (a last one at the end of the collapse;
                   -output_interval N adds one every N steps) with the grains' surfaces
       --profile   ex5's -collapse_profile CSV (t,x,h; t after the gate); without it no
                   profile, runout, height or repose line, and no Fig. 24
       --times     times after the gate, s, and 'end' (the last snapshot)
       --packing   ex5's -collapse_packing checkpoint: the exact state at the gate, for Fig. 19
                   and t = 0 where RUN.h5 has no snapshot at the gate
       --summary   ex5's -summary JSON: gate time and mean grain diameter, if RUN.h5 cannot say
       --detail    mesh cells per mean grain diameter drawn (vertex clustering; 0: every triangle)
       --renderer  Fig. 19 by matplotlib, or by pvbatch (ParaView) when it is on PATH (auto)
A time is drawn from the snapshot nearest to it among those nearer to it than to any other
time asked for, and its profile from the profile time nearest to that snapshot; a time with
no snapshot of its own is drawn from its profile alone. Missing inputs are errors (exit 2)
that name the file, what is missing and the ex5 option that writes it.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np

PROG = "plot_collapse_views.py"
TOL = 1e-7  # s: a snapshot this close to the gate's time is at the gate (ex5's dt is >= 1e-6 s)
ELEV, AZIM = 22.0, -62.0  # the fixed view of Fig. 19 (matplotlib's degrees): from the front (y < 0), the gate side, above


class InputError(Exception):
    pass


def note(msg):
    sys.stderr.write(f"{PROG}: {msg}\n")


SNAP_HINT = ("ex5 writes a snapshot into -output_file at the end of the collapse (unless -collapse_contacts 0), "
             "and one every N steps with -output_interval N")


# ---------------------------------------------------------------- reading

def open_run(path):
    import h5py
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file (ex5 writes its snapshots with -output_file {path}; {SNAP_HINT})")
    try:
        return h5py.File(path, "r")
    except OSError as e:
        raise InputError(f"{path}: not a readable HDF5 file ({e}); give ex5's -output_file")


def list_snapshots(f, path):
    snaps = []
    for k in f:
        if not k.startswith("snapshot_"):
            continue
        g = f[k]
        if "position" not in g or "time" not in g.attrs:
            continue
        snaps.append({"name": k, "time": float(g.attrs["time"]), "step": int(g.attrs.get("step", -1)),
                      "grains": int(g["position"].shape[0]), "surface": "surface" in g and "triangles" in g["surface"]})
    if not snaps:
        raise InputError(f"{path} holds no snapshot (/snapshot_N with positions): {SNAP_HINT}")
    return sorted(snaps, key=lambda s: s["time"])


def read_templates(f):
    """/shapes/template_NNN (body-frame viewer meshes) and their hashes; {} for spheres."""
    out = {}
    if "shapes" not in f:
        return out
    for k in f["shapes"]:
        m = re.match(r"template_(\d+)$", k)
        g = f["shapes"][k]
        if m and "vertices" in g and "triangles" in g:
            h = g.attrs.get("hash", b"")
            out[int(m.group(1))] = (np.asarray(g["vertices"][...], float), np.asarray(g["triangles"][...], np.int64),
                                    h.decode() if isinstance(h, bytes) else str(h))
    return out


def read_profile(path):
    """{t: h per bin} in file order and the bin width of the -collapse_profile CSV."""
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file (ex5 writes the free-surface profiles with -collapse_profile {path})")
    with open(path) as fh:
        head = fh.readline().strip().split(",")
        rows = [line.strip().split(",") for line in fh if line.strip()]
    if head != ["t", "x", "h"]:
        raise InputError(f"{path}: not a -collapse_profile CSV (header {','.join(head)}; expected t,x,h)")
    if not rows:
        raise InputError(f"{path}: no profile rows (ex5 -collapse_profile writes one block per -collapse_profile_times and one at the end)")
    try:
        a = np.array([[float(v) for v in r] for r in rows])
    except ValueError as e:
        raise InputError(f"{path}: a malformed row ({e}); expected t,x,h as ex5 -collapse_profile writes it")
    if a.shape[1] != 3:
        raise InputError(f"{path}: rows of {a.shape[1]} values; expected t,x,h")
    prof, order = {}, []
    for t in a[:, 0]:
        if t not in prof:
            prof[t] = None
            order.append(t)
    for t in order:
        k = a[:, 0] == t
        x, h = a[k, 1], a[k, 2]
        prof[t] = (x, h)
    x0 = prof[order[0]][0]
    bin_w = float(x0[1] - x0[0]) if len(x0) > 1 else float(2 * x0[0])
    return prof, order, bin_w


def read_summary(path):
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file (ex5 writes its summary with -summary {path})")
    try:
        return json.load(open(path))
    except ValueError as e:
        raise InputError(f"{path}: not a JSON summary ({e}); give ex5's -summary file")


def read_packing(path, templates, run):
    """The state at the gate from ex5's -collapse_packing checkpoint: time, gid, shape, x, q."""
    import h5py
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file (ex5 writes the packing at the gate with -collapse_packing {path})")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise InputError(f"{path}: not a readable HDF5 file ({e}); give ex5's -collapse_packing file")
    with f:
        if "checkpoint" not in f or "state" not in f["checkpoint"] or "collapse_length" not in f["checkpoint"].attrs:
            raise InputError(f"{path}: not a column-collapse packing (no /checkpoint/state with the column's attributes); "
                             "ex5 writes it with -collapse_packing")
        c = f["checkpoint"]
        st = np.asarray(c["state"][...], float)
        a = dict(c.attrs)
    if st.ndim != 2 or st.shape[1] < 22:
        raise InputError(f"{path}: /checkpoint/state is {st.shape}, not n x 22 (x, v, w, q, f, t, shape, flags, gid)")
    scene = a.get("scene_shapes", b"")
    scene = scene.decode() if isinstance(scene, bytes) else str(scene)
    want = {int(i): h for i, h in re.findall(r"shape (\d+): [^;]*?hash ([0-9a-f]+)", scene)}
    for i, (_, _, h) in templates.items():
        if i in want and want[i] != h:
            raise InputError(f"{path} was made with other grain templates than {run} (template {i}: hash {want[i]} against {h}): "
                             "give the packing of this run's -collapse_packing")
    shape = st[:, 19].astype(int)
    if templates and not set(np.unique(shape)) <= set(templates):
        raise InputError(f"{path}: grains of templates {sorted(set(np.unique(shape)) - set(templates))} that {run}'s /shapes lacks")
    return {"time": float(a["time"]), "x": st[:, 0:3], "q": st[:, 9:13], "shape": shape, "gid": st[:, 21].astype(np.int64)}


# ---------------------------------------------------------------- grains

def quat_matrices(q):
    """Body -> world rotations of quaternions stored (x, y, z, w), as ex5's surfaces use them."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
    return R


class Grains:
    """One state: grain ids, centres, and (if known) every grain's surface mesh in the world."""

    def __init__(self, label, t, gid, centre, V=None, T=None, tgi=None):
        self.label, self.t, self.gid, self.centre = label, t, gid, centre
        self.V, self.T, self.tgi = V, T, tgi  # vertices, triangles, grain index (into gid) per triangle
        self.n = len(centre)

    @property
    def mesh(self):
        return self.V is not None


def grains_from_snapshot(f, s, t_gate):
    g = f[s["name"]]
    pos = np.asarray(g["position"][...], float).reshape(-1, 3)
    t = s["time"] - t_gate
    if s["surface"]:
        sg = g["surface"]
        V = np.asarray(sg["vertices"][...], float).reshape(-1, 3)
        T = np.asarray(sg["triangles"][...], np.int64).reshape(-1, 3)
        tg = np.asarray(sg["gid"][...], np.int64).reshape(-1)
        ug, tgi = np.unique(tg, return_inverse=True)
        vgi = np.full(len(V), -1, np.int64)
        for k in range(3):
            vgi[T[:, k]] = tgi
        used = vgi >= 0
        cnt = np.bincount(vgi[used], minlength=len(ug))
        centre = np.stack([np.bincount(vgi[used], V[used, k], minlength=len(ug)) for k in range(3)], axis=1) / np.maximum(cnt, 1)[:, None]
        return Grains(s["name"], t, ug, centre, V, T, tgi)
    gid = np.asarray(g["gid"][...], float).astype(np.int64).reshape(-1) if "gid" in g else None
    return Grains(s["name"], t, gid, pos)


def grains_from_packing(p, templates, path, t_gate):
    label = f"packing {os.path.basename(path)}"
    order = np.argsort(p["gid"], kind="stable")
    x, q, shape, gid = p["x"][order], p["q"][order], p["shape"][order], p["gid"][order]
    if not templates:
        return Grains(label, p["time"] - t_gate, gid, x)
    R = quat_matrices(q)
    Vs, Ts, Gs, v0 = [], [], [], 0
    for i in range(len(x)):  # gid order, as ex5 writes its surfaces
        tv, tt, _ = templates[int(shape[i])]
        Vs.append(x[i] + tv @ R[i].T)
        Ts.append(tt + v0)
        Gs.append(np.full(len(tt), i, np.int64))
        v0 += len(tv)
    return Grains(label, p["time"] - t_gate, gid, x, np.concatenate(Vs), np.concatenate(Ts), np.concatenate(Gs))


def grain_volumes(G):
    """Each grain's mesh volume (divergence theorem about its centre); signed: < 0 for inward triangles."""
    c = G.centre[G.tgi]
    a, b, d = G.V[G.T[:, 0]] - c, G.V[G.T[:, 1]] - c, G.V[G.T[:, 2]] - c
    return np.bincount(G.tgi, np.einsum("ij,ij->i", a, np.cross(b, d)) / 6.0, minlength=G.n)


def decimate(G, h):
    """Vertex clustering on a grid of cell h, per grain: V, T, tgi of a coarser closed mesh."""
    vgi = np.full(len(G.V), -1, np.int64)
    for k in range(3):
        vgi[G.T[:, k]] = G.tgi
    q = np.floor((G.V - G.V.min(axis=0)) / h).astype(np.int64)
    span = q.max(axis=0) + 1
    if float(G.n) * float(np.prod(span.astype(float))) < 2.0 ** 62:
        key = ((np.maximum(vgi, 0) * span[0] + q[:, 0]) * span[1] + q[:, 1]) * span[2] + q[:, 2]
        _, inv = np.unique(key, return_inverse=True)
    else:
        _, inv = np.unique(np.column_stack([vgi, q]), axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    cnt = np.bincount(inv)
    NV = np.stack([np.bincount(inv, G.V[:, k]) for k in range(3)], axis=1) / cnt[:, None]
    NT = inv[G.T]
    ok = (NT[:, 0] != NT[:, 1]) & (NT[:, 1] != NT[:, 2]) & (NT[:, 0] != NT[:, 2])
    NT, tgi = NT[ok], G.tgi[ok]
    _, first = np.unique(np.sort(NT, axis=1), axis=0, return_index=True)
    first.sort()
    return NV, NT[first], tgi[first]


def faces(G, detail, dmean):
    """Triangles to draw: (corners n x 3 x 3, outward unit normals, grain index)."""
    sign = np.sign(grain_volumes(G))
    sign[sign == 0] = 1
    if detail > 0:
        V, T, tgi = decimate(G, dmean / detail)
    else:
        V, T, tgi = G.V, G.T, G.tgi
    P = V[T]
    n = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]) * sign[tgi][:, None]
    ln = np.linalg.norm(n, axis=1)
    k = ln > 0
    return P[k], n[k] / ln[k][:, None], tgi[k]


def visible(centre, view, dmean, depth_k=2.0):
    """Grains that can be seen along the unit vector `view` (from the eye into the scene): those
    within depth_k mean diameters of the nearest grain over the same cell (d/2) of the image plane."""
    u = np.cross(view, [0.0, 0.0, 1.0])
    if np.linalg.norm(u) < 1e-9:
        u = np.array([1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    w = np.cross(u, view)
    cu = np.floor(centre @ u / (0.5 * dmean)).astype(np.int64)
    cw = np.floor(centre @ w / (0.5 * dmean)).astype(np.int64)
    depth = centre @ view
    _, cell = np.unique(np.column_stack([cu, cw]), axis=0, return_inverse=True)
    cell = cell.reshape(-1)
    front = np.full(cell.max() + 1, np.inf)
    np.minimum.at(front, cell, depth)
    return depth <= front[cell] + depth_k * dmean


# ---------------------------------------------------------------- profile measures

def profile_measures(x, h, bin_w, dmean):
    """ex5's measures of one profile (docs/collapse.md): toe L, height H (highest point of the
    deposit that runs from the back wall), and the least-squares flank line h = c - x tan(theta)."""
    last = -1
    for b in range(len(h)):
        if h[b] > 0.5 * dmean:
            last = b
        else:
            break
    m = {"runout": (last + 1) * bin_w, "height": 0.0}
    if last < 0:
        return m
    crest = 0
    for b in range(last + 1):
        if h[b] > m["height"]:
            m["height"], crest = float(h[b]), b
    H = m["height"]
    start = crest
    for b in range(crest, last + 1):
        if h[b] >= 0.85 * H:
            start = b
    m["crest_x"] = float(x[start])
    sel = [b for b in range(start, last + 1) if 0.15 * H <= h[b] <= 0.85 * H]
    m["fit_bins"] = len(sel)
    if len(sel) >= 3:
        X, Y = x[sel], h[sel]
        vx, vy = ((X - X.mean()) ** 2).sum(), ((Y - Y.mean()) ** 2).sum()
        cxy = ((X - X.mean()) * (Y - Y.mean())).sum()
        slope = cxy / vx
        m["repose_angle"] = math.degrees(math.atan(-slope))
        m["repose_fit_r2"] = float(cxy * cxy / (vx * vy)) if vy > 0 else 0.0
        m["intercept"] = float(Y.mean() - slope * X.mean())
    elif m["runout"] > m["crest_x"]:
        m["repose_angle"] = math.degrees(math.atan(H / (m["runout"] - m["crest_x"])))
        m["repose_fit_r2"] = 0.0
    return m


# ---------------------------------------------------------------- choosing the times

def parse_times(text):
    out = []
    for s in text.split(","):
        s = s.strip()
        if not s:
            continue
        if s == "end":
            out.append("end")
            continue
        try:
            v = float(s)
        except ValueError:
            raise InputError(f"--times {text}: '{s}' is neither a time after the gate (s) nor 'end'")
        if v < 0:
            raise InputError(f"--times {text}: {v} is before the gate's opening")
        out.append(v)
    if not out:
        raise InputError(f"--times {text}: no time given")
    return out


def owners(values, req):
    """For each value the index of the requested time nearest to it (the first on a tie)."""
    r = np.asarray(req, float)
    return [int(np.argmin(np.abs(r - v))) for v in values]


def choose(req, cand_t, prof_t):
    """Per requested time: the candidate state (index or None) and the profile time (or None).
    A candidate serves the requested time it is nearest to; a time gets the nearest of the candidates
    it is served by. Its profile is the profile time nearest to that state (or, for a time without a
    state, the nearest of the profile times that serve it)."""
    own = owners(cand_t, req)
    pown = owners(prof_t, req) if prof_t else []
    out = []
    for j, T in enumerate(req):
        mine = [i for i, o in enumerate(own) if o == j]
        c = min(mine, key=lambda i: (abs(cand_t[i] - T), i)) if mine else None
        p = None
        if prof_t:
            if c is not None:
                p = min(prof_t, key=lambda v: abs(v - cand_t[c]))
            else:
                pm = [v for v, o in zip(prof_t, pown) if o == j]
                p = min(pm, key=lambda v: abs(v - T)) if pm else None
        out.append((c, p))
    return out


# ---------------------------------------------------------------- drawing

def shade(rgb, n, light):
    k = 0.38 + 0.62 * np.clip(n @ light, 0.0, 1.0)
    return np.clip(rgb[:, :3] * k[:, None], 0, 1)


LIGHT = np.array([-0.35, -0.75, 0.55]) / np.linalg.norm([-0.35, -0.75, 0.55])  # towards the light: front, left, above


def colour_of(G, x0, cmap, norm):
    """RGB per grain of G from its x at the gate (grey for a grain not in the initial state)."""
    rgb = np.tile([0.6, 0.6, 0.6, 1.0], (G.n, 1))
    if G.gid is not None and x0:
        xs = np.array([x0.get(int(g), np.nan) for g in G.gid])
        k = np.isfinite(xs)
        rgb[k] = cmap(norm(xs[k]))
    else:  # no ids to follow the grains by: their x in this state
        rgb = cmap(norm(G.centre[:, 0]))
    return rgb


def draw_side(ax, G, geo, rgb, dmean, window=None):
    """Grains of G projected on x-z as seen from y < 0: their front-facing triangles, painted
    far to near with Lambert shading, or (no surfaces) discs of the mean diameter."""
    from matplotlib.collections import EllipseCollection, PolyCollection
    if G is None:
        return
    view = np.array([0.0, 1.0, 0.0])
    if G.mesh:
        P, n, tgi = geo
        keep = visible(G.centre, view, dmean)[tgi] & (n[:, 1] < 0)
        if window is not None:
            (x0, x1), (z0, z1) = window
            lo, hi = P[:, :, [0, 2]].min(axis=1), P[:, :, [0, 2]].max(axis=1)
            keep &= (hi[:, 0] >= x0) & (lo[:, 0] <= x1) & (hi[:, 1] >= z0) & (lo[:, 1] <= z1)
        P, n, tgi = P[keep], n[keep], tgi[keep]
        order = np.argsort(-P[:, :, 1].mean(axis=1), kind="stable")  # far (large y) first
        P, n, tgi = P[order], n[order], tgi[order]
        col = shade(rgb[tgi], n, LIGHT)
        ax.add_collection(PolyCollection(P[:, :, [0, 2]], facecolors=col, edgecolors=col, linewidths=0.15, antialiased=True))
    else:
        keep = visible(G.centre, view, dmean)
        c = G.centre[keep]
        order = np.argsort(-c[:, 1], kind="stable")
        c, col = c[order], rgb[keep][order]
        depth = (c[:, 1] - c[:, 1].min()) / max(np.ptp(c[:, 1]), 1e-12) if len(c) else c[:, 1]
        col = col[:, :3] * (1 - 0.45 * depth)[:, None]
        ax.add_collection(EllipseCollection(np.full(len(c), dmean), np.full(len(c), dmean), np.zeros(len(c)), units="xy",
                                            offsets=c[:, [0, 2]], offset_transform=ax.transData, facecolors=col,
                                            edgecolors=(0, 0, 0, 0.35), linewidths=0.3))


def repose_span(fit):
    """x from the flank's start to where the fitted line meets the floor (or the toe, if nearer)."""
    t = math.tan(math.radians(fit["repose_angle"]))
    x1 = min(fit["runout"], fit["intercept"] / t) if t > 0 else fit["runout"]
    return np.array([fit["crest_x"], max(x1, fit["crest_x"])])


def draw_profile(ax, prof, pt, fit=None, label=True):
    x, h = prof[pt]
    ax.plot(x, h, drawstyle="steps-mid", color="k", lw=1.0, label=f"profile t = {pt:g} s" if label else None)
    if fit and "intercept" in fit:
        xs = repose_span(fit)
        ax.plot(xs, fit["intercept"] - xs * math.tan(math.radians(fit["repose_angle"])), "--", color="tab:red", lw=1.3,
                label=f"repose line θr = {fit['repose_angle']:.1f}° (R² {fit['repose_fit_r2']:.3f})")


def fig19_matplotlib(states, rgbs, geos, dmean, marks, path, plt, cmap, norm):
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    e, a = math.radians(ELEV), math.radians(AZIM)
    eye = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
    lo = np.min([G.centre.min(axis=0) for G in states], axis=0) - dmean
    hi = np.max([G.centre.max(axis=0) for G in states], axis=0) + dmean
    lo[2] = 0.0
    span = hi - lo
    fig = plt.figure(figsize=(11, 4.6))
    for k, (G, rgb, geo, title) in enumerate(zip(states, rgbs, geos, ("(a) initial packing", "(b) end of collapse"))):
        ax = fig.add_axes([0.0 + 0.45 * k, 0.0, 0.47, 0.92], projection="3d")
        ax.computed_zorder = False  # the marks on the front face over the grains, in the order drawn
        if G.mesh:
            P, n, tgi = geo
            keep = visible(G.centre, -eye, dmean)[tgi] & (n @ eye > 0)
            P, n, tgi = P[keep], n[keep], tgi[keep]
            col = shade(rgb[tgi], n, LIGHT)
            ax.add_collection3d(Poly3DCollection(P, facecolors=col, edgecolors=col, linewidths=0.1))
        else:
            keep = visible(G.centre, -eye, dmean)
            c = G.centre[keep]
            ax.scatter(c[:, 0], c[:, 1], c[:, 2], c=rgb[keep][:, :3], s=max(4.0, 4000 * dmean / span.max()), depthshade=True,
                       edgecolors="none")
        for (xs, zs, txt, col, ha) in marks[k]:  # on the front face y = lo
            ax.plot(xs, [lo[1]] * len(xs), zs, color=col, lw=1.4)
            ax.text(xs[-1], lo[1], zs[-1], txt, color=col, fontsize=7, ha=ha, va="bottom")
        ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1]), ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(tuple(span / span.max()), zoom=1.05)
        ax.view_init(elev=ELEV, azim=AZIM)
        ax.yaxis.set_major_locator(MaxNLocator(2))  # the depth is short: two ticks
        ax.set_xlabel("x (m)", fontsize=7), ax.set_ylabel("y (m)", fontsize=7), ax.set_zlabel("z (m)", fontsize=7)
        ax.tick_params(labelsize=6)
        ax.set_title(f"{title}: t = {G.t:.3f} s after the gate, {G.n} grains ({G.label})", fontsize=8, y=0.97)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, cax=fig.add_axes([0.935, 0.25, 0.012, 0.5]))
    cb.set_label("x at the gate (m)", fontsize=7)
    cb.ax.tick_params(labelsize=6)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_vtk(path, P, cell):
    """Legacy binary VTK polydata of triangles P (n x 3 x 3) with cell scalars x0."""
    n = len(P)
    with open(path, "wb") as fh:
        fh.write(b"# vtk DataFile Version 3.0\nreef grains\nBINARY\nDATASET POLYDATA\n")
        fh.write(f"POINTS {3 * n} float\n".encode())
        fh.write(P.reshape(-1, 3).astype(">f4").tobytes())
        fh.write(f"\nPOLYGONS {n} {4 * n}\n".encode())
        idx = np.column_stack([np.full(n, 3), np.arange(3 * n).reshape(-1, 3)]).astype(">i4")
        fh.write(idx.tobytes())
        fh.write(f"\nCELL_DATA {n}\nSCALARS x0 float 1\nLOOKUP_TABLE default\n".encode())
        fh.write(cell.astype(">f4").tobytes())
        fh.write(b"\n")


def fig19_pvbatch(states, geos, x0s, dmean, marks, path, plt, cmap, norm, pvbatch):
    """Fig. 19 rendered by ParaView's pvbatch (two images), composed and labelled by matplotlib."""
    e, a = math.radians(ELEV), math.radians(AZIM)
    eye = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
    with tempfile.TemporaryDirectory() as d:
        pngs = []
        for k, (G, geo, x0) in enumerate(zip(states, geos, x0s)):
            if not G.mesh:
                raise RuntimeError("no surfaces to render")
            P, n, tgi = geo
            vtk, png = os.path.join(d, f"g{k}.vtk"), os.path.join(d, f"g{k}.png")
            write_vtk(vtk, P, x0[tgi])
            c = 0.5 * (P.reshape(-1, 3).min(axis=0) + P.reshape(-1, 3).max(axis=0))
            r = np.linalg.norm(np.ptp(P.reshape(-1, 3), axis=0))
            cam = c + 1.6 * r * eye
            script = os.path.join(d, f"r{k}.py")
            with open(script, "w") as fh:
                fh.write(
                    "from paraview.simple import *\n"
                    f"r = LegacyVTKReader(FileNames=[{vtk!r}])\n"
                    "v = CreateView('RenderView')\nv.ViewSize = [1100, 900]\nv.OrientationAxesVisibility = 0\n"
                    "try:\n    v.UseColorPaletteForBackground = 0\nexcept Exception:\n    pass\nv.Background = [1, 1, 1]\n"
                    "s = Show(r, v)\nColorBy(s, ('CELLS', 'x0'))\nlut = GetColorTransferFunction('x0')\n"
                    "lut.ApplyPreset('Viridis (matplotlib)', True)\n"
                    f"lut.RescaleTransferFunction({norm.vmin!r}, {norm.vmax!r})\n"
                    f"v.CameraPosition = {list(map(float, cam))!r}\nv.CameraFocalPoint = {list(map(float, c))!r}\n"
                    "v.CameraViewUp = [0, 0, 1]\nRender(v)\n"
                    f"SaveScreenshot({png!r}, v, ImageResolution=[1100, 900])\n")
            p = subprocess.run([pvbatch, script], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
            if p.returncode != 0 or not os.path.exists(png):
                raise RuntimeError(f"pvbatch failed ({p.returncode}): {p.stdout[-400:]}")
            pngs.append(png)
        import matplotlib.image as mpimg
        fig, axs = plt.subplots(1, 2, figsize=(11, 4.8))
        for ax, png, G, title in zip(axs, pngs, states, ("(a) initial packing", "(b) end of collapse")):
            ax.imshow(mpimg.imread(png))
            ax.axis("off")
            ax.set_title(f"{title}: t = {G.t:.3f} s after the gate\n{G.n} grains ({G.label}); rendered by pvbatch", fontsize=8)
        for ax, m in zip(axs, marks):
            ax.text(0.02, 0.02, "\n".join(t for _, _, t, _, _ in m), transform=ax.transAxes, fontsize=7)
        sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=list(axs), shrink=0.5, pad=0.02).set_label("x at the gate (m)", fontsize=7)
        fig.savefig(path, dpi=95)
        plt.close(fig)


def side_title(v):
    if v["t"] is None:
        return f"t = {v['profile_t']:g} s after the gate: profile only (no snapshot near it)"
    s = f"t = {v['t']:.3f} s after the gate ({v['source']}, {v['grains']} grains)"
    if v["requested"] != "end" and abs(v["t"] - v["requested"]) > TOL:
        s += f", nearest to {v['requested']:g} s"
    if v.get("profile_t") is not None:
        s += f"; profile t = {v['profile_t']:g} s"
        if "runout" in v:
            s += f": H = {v['height']:.4f} m, L = {v['runout']:.4f} m"
    return s


def side_axes(ax, xlim, zlim, small=False):
    ax.set_xlim(*xlim), ax.set_ylim(*zlim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)", fontsize=7 if small else 8)
    ax.set_ylabel("z (m)", fontsize=7 if small else 8)
    ax.tick_params(labelsize=6 if small else 7)


# ---------------------------------------------------------------- main

def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description="The paper's Fig. 19 and Figs. 21-24 from an ex5 run (docs/paper-figures.md).")
    ap.add_argument("run", metavar="RUN.h5", help="ex5's -output_file (snapshots with the grains' surfaces)")
    ap.add_argument("--profile", metavar="PROFILE.csv", help="ex5's -collapse_profile CSV (t,x,h)")
    ap.add_argument("--times", default="0,0.2,0.4,0.6,1.0,end", help="times after the gate (s) and 'end' (default %(default)s)")
    ap.add_argument("--packing", metavar="PACKING.h5", help="ex5's -collapse_packing checkpoint: the state at the gate")
    ap.add_argument("--summary", metavar="S.json", help="ex5's -summary (gate time, mean grain diameter)")
    ap.add_argument("--out", metavar="PREFIX", help="prefix of the PNGs (default: RUN without .h5)")
    ap.add_argument("--detail", type=float, default=6.0, help="mesh cells per mean grain diameter drawn (0: every triangle; default %(default)s)")
    ap.add_argument("--renderer", choices=("auto", "matplotlib", "pvbatch"), default="auto",
                    help="Fig. 19 by pvbatch when it is on PATH (auto), or always by matplotlib")
    a = ap.parse_args(argv)
    prefix = a.out or (a.run[:-3] if a.run.endswith(".h5") else a.run)
    try:  # every input read and checked before anything is drawn
        req_in = parse_times(a.times)
        f = open_run(a.run)
        snaps = list_snapshots(f, a.run)
        templates = read_templates(f)
        prof, prof_order, bin_w = read_profile(a.profile) if a.profile else (None, [], None)
        summ = read_summary(a.summary) if a.summary else None
        pack = read_packing(a.packing, templates, a.run) if a.packing else None
        folder = os.path.dirname(prefix)
        if folder and not os.path.isdir(folder):
            raise InputError(f"--out {prefix}: the folder {folder} does not exist")
        pvbatch = shutil.which("pvbatch")
        if a.renderer == "pvbatch" and not pvbatch:
            raise InputError("--renderer pvbatch: no pvbatch on PATH (ParaView's batch renderer); use --renderer matplotlib")
        # When the gate opened (absolute time): /fabric, the summary, the packing, or the end.
        if "fabric" in f and "initial_time" in f["fabric"].attrs:
            t_gate, gate_src = float(f["fabric"].attrs["initial_time"]), "/fabric initial_time"
        elif summ is not None and "gate_time" in summ:
            t_gate, gate_src = float(summ["gate_time"]), f"{a.summary} gate_time"
        elif pack is not None:
            t_gate, gate_src = pack["time"], f"{a.packing} time"
        elif prof is not None and "contacts_final" in f and "time" in f["contacts_final"].attrs:
            t_gate, gate_src = float(f["contacts_final"].attrs["time"]) - prof_order[-1], "/contacts_final time - the last profile time"
        else:
            raise InputError(f"{a.run} does not say when the gate opened (no /fabric, and no /contacts_final with a --profile): "
                             "give --summary S.json (ex5 -summary) or --packing (ex5 -collapse_packing)")
        if pack is not None and abs(pack["time"] - t_gate) > TOL:
            raise InputError(f"{a.packing}: its state is at t = {pack['time']:.6f} s, the gate of {a.run} opened at {t_gate:.6f} s "
                             "(another run's packing?): give this run's -collapse_packing")
        before = [s for s in snaps if s["time"] < t_gate - TOL]
        after = [s for s in snaps if s["time"] >= t_gate - TOL]
        if not after:
            raise InputError(f"{a.run}: no snapshot after the gate opened at t = {t_gate:.4f} s ({len(snaps)} before it, the last at "
                             f"{snaps[-1]['time']:.4f} s): {SNAP_HINT}; a run stopped before its end writes none")
        # The mean grain diameter d (toe rule h > d/2, Fig. 24's height): the summary's, else the default profile bin's 2 x.
        if summ is not None and "mean_diameter" in summ:
            dmean, d_src = float(summ["mean_diameter"]), "summary mean_diameter"
        elif bin_w is not None:
            dmean, d_src = 2.0 * bin_w, "twice the profile bin (ex5's default -collapse_profile_bin is d/2)"
        else:
            dmean, d_src = None, "grain meshes"
    except InputError as e:
        sys.stderr.write(f"{PROG}: error: {e}\n")
        return 2
    if before:
        note(f"{len(before)} snapshots before the gate's opening (fill, relax) are not drawn")

    # The states that can be drawn, times after the gate: the packing (at the gate) and the snapshots after it.
    cand = [("snap", s) for s in after]
    at_gate = any(abs(s["time"] - t_gate) <= TOL for s in after)
    if pack is not None and not at_gate:
        cand = [("pack", None)] + cand
    cand_t = [0.0 if k == "pack" else s["time"] - t_gate for k, s in cand]
    t_last = max(cand_t[-1], prof_order[-1] if prof_order else cand_t[-1])
    req, dropped = [], []
    for T in req_in:
        v = cand_t[-1] if T == "end" else T
        if T != "end" and v > t_last + TOL:
            dropped.append({"requested": T, "why": f"after the run's end, {t_last:.4g} s after the gate"})
        elif any(abs(v - (cand_t[-1] if r == "end" else r)) <= TOL for r in req):
            dropped.append({"requested": T, "why": "the same time as another"})
        else:
            req.append(T)
    req_v = [cand_t[-1] if T == "end" else T for T in req]
    chosen = choose(req_v, cand_t, prof_order)
    for d in dropped:
        note(f"time {d['requested']} left out: {d['why']}")

    cache = {}

    def state(i):
        if i not in cache:
            k, s = cand[i]
            cache[i] = grains_from_packing(pack, templates, a.packing, t_gate) if k == "pack" else grains_from_snapshot(f, s, t_gate)
        return cache[i]

    views = []
    for T, (c, p) in zip(req, chosen):
        if c is None and p is None:
            dropped.append({"requested": T, "why": "no snapshot and no profile nearer to it than to another time"})
            note(f"time {T} left out: no snapshot and no profile nearer to it than to another time asked for")
            continue
        v = {"requested": T, "t": None, "source": None, "grains": 0, "profile_t": p}
        if c is not None:
            G = state(c)
            v.update(t=float(G.t), source=G.label, grains=int(G.n))
            if cand[c][0] == "snap" and G.n != cand[c][1]["grains"]:
                note(f"{G.label}: {G.n} grains with a surface against {cand[c][1]['grains']} positions")
        else:
            note(f"time {T}: no snapshot nearer to it than to another time; drawn from the profile at {p:g} s alone "
                 "(ex5 -output_interval N writes a snapshot every N steps)")
        views.append([v, c])
    if not views:
        sys.stderr.write(f"{PROG}: error: nothing to draw at --times {a.times}: the run covers 0 to {t_last:.4g} s after the gate\n")
        return 2

    # Fig. 19's two states: the gate (the packing or a snapshot at the gate, else the first after it) and the last snapshot.
    i0 = 0
    i1 = len(cand) - 1
    G0, G1 = state(i0), state(i1)
    if abs(G0.t) > TOL:
        note(f"no state at the gate in {a.run}: Fig. 19 (a) shows the first snapshot after it, t = {G0.t:.4f} s "
             "(--packing PACKING.h5, ex5's -collapse_packing, gives the gate itself)")
    if dmean is None:  # no profile, no summary: the grains' own equivalent diameter
        if G0.mesh:
            dmean = float(np.mean((6 * np.abs(grain_volumes(G0)) / math.pi) ** (1 / 3)))
        else:
            sys.stderr.write(f"{PROG}: error: {a.run} holds grain centres only (no surfaces): give --profile or --summary for the grain size\n")
            return 2

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize
    cmap = plt.get_cmap("viridis")
    if G0.gid is not None:
        x0 = {int(g): float(x) for g, x in zip(G0.gid, G0.centre[:, 0])}
        norm = Normalize(min(x0.values()), max(x0.values()))
    else:
        x0 = {}
        norm = Normalize(G0.centre[:, 0].min(), G0.centre[:, 0].max())
    if any(state(c).gid is None for _, c in views if c is not None):
        note("snapshots without grain ids (points only: ex5 writes them with -output_fields gid): their grains are coloured by their x in that view")
    flat = sorted({G.label for G in [G0, G1] + [state(c) for _, c in views if c is not None] if not G.mesh})
    if flat:
        note(f"no grain surfaces in {', '.join(flat)} (spheres, -output_surfaces 0, or no /shapes for the packing): "
             f"grains drawn as shaded discs/points of the mean diameter {dmean:.4g} m")

    geo = {}

    def geometry(i):
        if i not in geo:
            G = state(i)
            geo[i] = faces(G, a.detail, dmean) if G.mesh else None
        return geo[i]

    # Profile measures per view; the last profile's fit is the repose line.
    out = {"file": a.run, "profile": a.profile, "gate_time": t_gate, "gate_source": gate_src,
           "mean_diameter": dmean, "mean_diameter_source": d_src, "snapshots_after_gate": len(after), "snapshots_before_gate": len(before)}
    final_fit = None
    if prof is not None:
        final_fit = profile_measures(*prof[prof_order[-1]], bin_w, dmean)
        final_fit["t"] = prof_order[-1]
    for v, c in views:
        if v["profile_t"] is not None:
            m = profile_measures(*prof[v["profile_t"]], bin_w, dmean)
            v["height"], v["runout"] = m["height"], m["runout"]
    figures = []

    # Fig. 19
    def marks_of(G, pt, fit):
        if prof is None or pt is None:
            return []
        m = fit or profile_measures(*prof[pt], bin_w, dmean)
        out_m = [([0, 0], [0, m["height"]], f"H = {m['height']:.3f} m ", "k", "right"),
                 ([0, m["runout"]], [0, 0], f"L = {m['runout']:.3f} m", "k", "left")]
        if fit and "intercept" in fit:
            xs = repose_span(fit)
            out_m.append((list(xs), list(fit["intercept"] - xs * math.tan(math.radians(fit["repose_angle"]))),
                          f" θr = {fit['repose_angle']:.1f}°", "tab:red", "left"))
        return out_m

    p0 = min(prof_order, key=lambda t: abs(t - G0.t)) if prof else None
    marks = [marks_of(G0, p0, None), marks_of(G1, prof_order[-1] if prof else None, final_fit)]
    rgbs = [colour_of(G, x0, cmap, norm) for G in (G0, G1)]
    fig19 = prefix + "_fig19.png"
    renderer = "matplotlib"
    if a.renderer != "matplotlib" and pvbatch and G0.mesh and G1.mesh:
        try:
            x0s = [np.array([x0.get(int(g), np.nan) for g in G.gid]) for G in (G0, G1)]
            fig19_pvbatch([G0, G1], [geometry(i0), geometry(i1)], x0s, dmean, marks, fig19, plt, cmap, norm, pvbatch)
            renderer = "pvbatch"
        except (RuntimeError, OSError, subprocess.SubprocessError) as e:
            if a.renderer == "pvbatch":
                sys.stderr.write(f"{PROG}: error: {e}\n")
                return 2
            note(f"pvbatch did not render Fig. 19 ({e}); drawn by matplotlib")
    if renderer == "matplotlib":
        fig19_matplotlib([G0, G1], rgbs, [geometry(i0), geometry(i1)], dmean, marks, fig19, plt, cmap, norm)
    figures.append(fig19)
    out["fig19"] = {"renderer": renderer, "view": {"elev": ELEV, "azim": AZIM},
                    "initial": {"t": float(G0.t), "source": G0.label, "grains": int(G0.n)},
                    "deposit": {"t": float(G1.t), "source": G1.label, "grains": int(G1.n)}}

    # Figs. 21-23: one side view per time and the panel.
    xs_all = [state(c).centre[:, 0].max() + dmean for _, c in views if c is not None]
    xs_all += [v["runout"] + dmean for v, _ in views if "runout" in v]
    xlim = (0.0, 1.04 * max(xs_all + [G0.centre[:, 0].max() + dmean]))
    zlim = (0.0, 1.06 * max([G0.centre[:, 2].max() + dmean] + [v["height"] for v, _ in views if "height" in v]))
    last_view = views[-1][0]
    for v, c in views:
        G = state(c) if c is not None else None
        rgb = colour_of(G, x0, cmap, norm) if G is not None else None
        fit = final_fit if (v is last_view and final_fit and v["profile_t"] == final_fit["t"]) else None
        wide = 9.0
        fig, ax = plt.subplots(figsize=(wide, max(2.4, wide * (zlim[1] / xlim[1]) + 1.1)))
        draw_side(ax, G, geometry(c) if c is not None else None, rgb, dmean)
        if v["profile_t"] is not None:
            draw_profile(ax, prof, v["profile_t"], fit)
            ax.legend(fontsize=7, loc="upper right")
        side_axes(ax, xlim, zlim)
        ax.set_title(side_title(v), fontsize=8)
        fig.tight_layout()
        tv = v["t"] if v["t"] is not None else v["profile_t"]
        p = f"{prefix}_fig21_t{tv:.3f}.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        v["file"] = p
        figures.append(p)
    rows = len(views)
    wide = 8.0
    fig, axs = plt.subplots(rows, 1, figsize=(wide, rows * (wide * zlim[1] / xlim[1] + 0.5) + 0.6), squeeze=False)
    for ax, (v, c) in zip(axs[:, 0], views):
        G = state(c) if c is not None else None
        draw_side(ax, G, geometry(c) if c is not None else None, colour_of(G, x0, cmap, norm) if G is not None else None, dmean)
        if v["profile_t"] is not None:
            fit = final_fit if (v is last_view and final_fit and v["profile_t"] == final_fit["t"]) else None
            draw_profile(ax, prof, v["profile_t"], fit, label=fit is not None)
            if fit:
                ax.legend(fontsize=6, loc="upper right")
        side_axes(ax, xlim, zlim, small=True)
        ax.set_title(side_title(v), fontsize=7)
    fig.tight_layout()
    p = prefix + "_fig21_sides.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    figures.append(p)

    # Fig. 24: the toe at the end.
    if final_fit is not None and final_fit["runout"] > 0:
        L = final_fit["runout"]
        win = ((0.75 * L, L + dmean), (0.0, 3.0 * dmean))
        fig, ax = plt.subplots(figsize=(9, max(2.6, 9 * win[1][1] / (win[0][1] - win[0][0]) + 1.2)))
        draw_side(ax, G1, geometry(i1), rgbs[1], dmean, window=win)
        seen = "intercept" in final_fit and repose_span(final_fit)[1] > win[0][0]  # the flank line reaches the window
        draw_profile(ax, prof, final_fit["t"], final_fit if seen else None)
        ax.axvline(L, color="tab:blue", lw=1.0, ls=":", label=f"toe L_f = {L:.4f} m")
        ax.legend(fontsize=7, loc="upper right")
        side_axes(ax, win[0], win[1])
        ax.set_title(f"toe at t = {G1.t:.3f} s after the gate ({G1.label}): x from 0.75 L_f, heights up to 3 d (d = {dmean * 1e3:.2f} mm)",
                     fontsize=8)
        fig.tight_layout()
        p = prefix + "_fig24_toe.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        figures.append(p)
        out["toe"] = {"x": list(win[0]), "z": list(win[1])}
    else:
        note("no --profile (or no deposit in it): Fig. 24 left out (ex5 writes the profile with -collapse_profile)")
    f.close()

    out["views"] = [v for v, _ in views]
    out["dropped"] = dropped
    if final_fit is not None:
        out["final"] = final_fit
        if summ is not None:
            out["summary"] = {k: summ[k] for k in ("repose_angle", "repose_fit_r2", "runout_length", "final_height", "initial_height")
                              if k in summ}
    out["figures"] = figures
    for p in figures:
        note(f"wrote {p}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
