"""scripts/calibrate --fit: find the ex5 parameters that give a measured summary (docs/calibration.md).

usage: scripts/calibrate --fit repose_angle=THETA[:SD] [--fit runout_ratio=R[:SD]] ...
                         --vary NAME=LO:HI [--vary NAME=LO:HI ...] [--base FILE.opts]
                         [--packings K] [--budget N] [--jobs N] [--np N] [--exe EX5] [--out DIR]
                         [-- extra ex5 options]

Every evaluation runs  ex5 -options_file BASE -generator_seed k -NAME VALUE ...  over each of
K packings DIR/packing-k.h5 (filled once, by the first evaluation, at the base's values) and
takes the mean over the packings. A Gaussian-process surrogate of each summary against the
parameters (noise: the pooled between-packing variance of the mean, plus a fitted nugget)
gives the posterior of the parameters on a grid over the box; the next evaluation goes where
that posterior has mass and the surrogate is least certain. Out: DIR/fit.json, DIR/fit.png,
DIR/calibrated.opts. An evaluation whose DIR/evals/eNNN/pK/summary.json exists is finished,
so a rerun continues where the last one stopped. Exit status 3: the target is outside what
the box can reach (said in fit.json and on the terminal, nothing fitted).
"""
import argparse
import concurrent.futures as cf
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import minimize
from scipy.stats import norm

# Summaries a target may name: default SD (the measurement's own uncertainty) and physical range.
TARGETS = {"repose_angle": (1.0, 0.0, 90.0), "runout_ratio": (0.05, 0.0, math.inf),
           "runout_length": (0.002, 0.0, math.inf), "final_height": (0.001, 0.0, math.inf),
           "rest_time": (0.05, 0.0, math.inf)}
UNITS = {"repose_angle": "deg", "runout_length": "m", "final_height": "m", "rest_time": "s", "runout_ratio": ""}


# A repose angle whose flank fit has R^2 below this (a column that hardly moved, so there is
# no flank to fit) is not a measurement: it is left out of its evaluation's mean.
MIN_FIT_R2 = 0.5


def measured(s, name):
    """The summary's value of a target, NaN where it was not measured."""
    if name == "repose_angle" and s.get("repose_fit_r2", 1.0) < MIN_FIT_R2:
        return float("nan")
    return s[name]


def fail(msg):
    raise SystemExit(f"calibrate --fit: {msg}")


# ---------------------------------------------------------------- arguments
def parse_target(s):
    m = re.fullmatch(r"([a-z_]+)=([-+0-9.eE]+)(?::([-+0-9.eE]+))?", s)
    if not m:
        fail(f"--fit {s!r}: expected NAME=VALUE[:SD], e.g. repose_angle=28:1")
    name = m.group(1)
    if name not in TARGETS:
        fail(f"--fit {name}: not a summary that can be fitted (one of {', '.join(TARGETS)})")
    sd0, lo, hi = TARGETS[name]
    val = float(m.group(2))
    sd = float(m.group(3)) if m.group(3) else sd0
    if not (lo < val < hi):
        fail(f"--fit {name}={val}: no collapse can give this ({name} lies between {lo} and {hi})")
    if not sd > 0:
        fail(f"--fit {name}: the SD must be > 0 (got {sd})")
    return {"name": name, "value": val, "sd": sd}


def read_profile(path):
    """(x, h) of a deposit's free surface: a CSV x,h, or ex5's t,x,h (the last time); a header is skipped."""
    rows = []
    for line in open(path):
        f = [c.strip() for c in line.split(",")]
        try:
            rows.append([float(c) for c in f])
        except ValueError:
            continue  # header
    if not rows or len({len(r) for r in rows}) != 1 or len(rows[0]) not in (2, 3):
        return None
    a = np.array(rows)
    if a.shape[1] == 3:
        a = a[a[:, 0] == a[:, 0].max()][:, 1:]
    return a[np.argsort(a[:, 0])]


def profile_targets(spec, n):
    """--profile FILE.csv[:SD]: the measured heights at n stations from the profile's start to its toe."""
    path, _, sd = spec.partition(":")
    if not os.path.isfile(path):
        fail(f"--profile {path} does not exist")
    a = read_profile(path)
    if a is None or len(a) < 2:
        fail(f"--profile {path}: expected rows x,h (or ex5's t,x,h), at least two")
    if (a[:, 1] < 0).any() or not (a[:, 1] > 0).any():
        fail(f"--profile {path}: heights must be >= 0, some > 0")
    sd = float(sd) if sd else 0.002
    if not sd > 0:
        fail("--profile: the SD must be > 0")
    toe = a[a[:, 1] > 0][-1, 0]
    xs = np.linspace(a[0, 0], toe, n)
    return [{"name": f"h({x:.4g} m)", "value": float(np.interp(x, a[:, 0], a[:, 1])), "sd": sd, "x": float(x), "unit": "m"} for x in xs]


def add_profile(s, path, targets):
    """The collapse's final heights at the stations of the profile targets, as keys of its summary."""
    st = [t for t in targets if "x" in t]
    if st:
        a = read_profile(path)
        for t in st:
            s[t["name"]] = float(np.interp(t["x"], a[:, 0], a[:, 1], left=a[0, 1], right=0.0))
    return s


def parse_vary(s):
    m = re.fullmatch(r"-?([A-Za-z0-9_]+)=([^:]*):(.*)", s)
    if not m:
        fail(f"--vary {s!r}: expected NAME=LO:HI, e.g. contact_mu=0.05:0.9")
    name = m.group(1)
    try:
        lo, hi = float(m.group(2)), float(m.group(3))
    except ValueError:
        fail(f"--vary {name}: LO and HI must be numbers (got {m.group(2)!r}:{m.group(3)!r})")
    if not (math.isfinite(lo) and math.isfinite(hi)):
        fail(f"--vary {name}: the range must be finite")
    if lo == hi:
        fail(f"--vary {name}={lo}:{hi}: the range is empty")
    if lo > hi:
        fail(f"--vary {name}={lo}:{hi}: the range is inverted (LO must be below HI)")
    return {"name": name, "lo": lo, "hi": hi}


def read_opts(path):
    """[(option, value)] of an options file, in order (comments dropped)."""
    out = []
    for line in open(path):
        s = line.split("#")[0].split(None, 1)
        if s:
            out.append((s[0], s[1].strip() if len(s) > 1 else ""))
    return out


def split_extra(extra):
    """ex5 command-line options as [(option, value)]; a negative number is a value."""
    out, i = [], 0
    while i < len(extra):
        k = extra[i]
        v = ""
        if i + 1 < len(extra) and not re.fullmatch(r"-[A-Za-z_].*", extra[i + 1]):
            v = extra[i + 1]
            i += 1
        out.append((k, v))
        i += 1
    return out


# ---------------------------------------------------------------- running ex5
def ex5_cmd(args, files, values, k, d, extra):
    cmd = ([args.mpiexec, "-n", str(args.np)] if args.np > 1 else []) + [args.exe, "-options_file", args.base,
                                                                          "-generator_seed", str(k)]
    for name, v in values.items():
        cmd += [f"-{name}", repr(float(v))]
    cmd += files + extra
    return cmd


def check_base(args, vary, extra, env):
    """One short run (the first pack of a fill) with -help: the base runs, every --vary name is read."""
    d = os.path.join(args.out, "check")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    values = {p["name"]: p["lo"] for p in vary}
    cmd = ex5_cmd(args, ["-collapse_packing", os.path.join(d, "packing.h5"), "-summary", os.path.join(d, "summary.json")],
                  values, 1, d, extra) + ["-help", "-options_left_error", "-collapse_wall_limit", "0"]
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, timeout=600)
    except subprocess.TimeoutExpired:
        fail(f"the check run of the base did not end in 600 s: {' '.join(cmd)}")
    out = p.stdout
    with open(os.path.join(d, "log.txt"), "w") as f:
        f.write(" ".join(cmd) + "\n" + out)
    unknown = [p_["name"] for p_ in vary if not re.search(rf"(^|\s)-{re.escape(p_['name'])}\s*<", out, re.M)]
    if unknown:
        fail(f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)}: ex5 with {args.base} does not read "
             f"{', '.join('-' + u for u in unknown)} (see {args.exe} -options_file {args.base} -help)")
    if p.returncode != 0:
        lines = out.splitlines()
        # PETSc's error message (between its header and the options left), else the log's end.
        first = next((i for i, l in enumerate(lines) if "PETSC ERROR: ----" in l and "Error Message" in l), None)
        if first is not None:
            msg = []
            for l in lines[first + 1:]:
                if any(w in l for w in ("WARNING! There are option", "Option left", "See https", "-----")):
                    break
                msg.append(l.split("PETSC ERROR:", 1)[-1].strip())
            tail = "\n".join(m for m in msg if m)
        else:
            tail = "\n".join(l for l in lines[-15:] if l.strip())
        fail(f"the base does not run (exit {p.returncode}; {os.path.join(d, 'log.txt')}):\n{tail}")
    shutil.rmtree(d, ignore_errors=True)


def run_one(args, ev, k, extra, env):
    """Packing k of evaluation ev; returns (summary or None, message)."""
    d = os.path.join(ev["dir"], f"p{k}")
    summ = os.path.join(d, "summary.json")
    if os.path.exists(summ):
        return json.load(open(summ)), "done before"
    os.makedirs(d, exist_ok=True)
    files = ["-collapse_packing", os.path.join(args.out, f"packing-{k}.h5"), "-collapse_profile", os.path.join(d, "profile.csv"),
             "-output_file", os.path.join(d, "output.h5"), "-summary", summ + ".part"]
    cmd = ex5_cmd(args, files, ev["values"], k, d, extra)
    with open(os.path.join(d, "log.txt"), "w") as log:
        log.write(" ".join(cmd) + "\n")
        log.flush()
        p = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    if p.returncode != 0 or not os.path.exists(summ + ".part"):
        return None, f"FAILED (exit {p.returncode}, see {os.path.join(d, 'log.txt')})"
    s = json.load(open(summ + ".part"))
    s["load_average"] = os.getloadavg()[1]
    with open(summ + ".part", "w") as f:
        json.dump(s, f, indent=1)
    os.replace(summ + ".part", summ)  # only a complete collapse counts
    return s, "ran"


# ---------------------------------------------------------------- Gaussian process
def matern52(X1, X2, ls):
    r = np.sqrt(np.maximum(((X1[:, None, :] - X2[None, :, :]) / ls) ** 2, 0).sum(-1)) * math.sqrt(5)
    return (1 + r + r * r / 3) * np.exp(-r)


class GP:
    """GP on [0,1]^d, Matern 5/2, known per-point noise (alpha) plus a fitted nugget; y standardised."""

    def __init__(self, X, y, alpha):
        self.X, self.mu, self.sc = X, y.mean(), y.std() if y.std() > 0 else 1.0
        self.y = (y - self.mu) / self.sc
        self.alpha = alpha / self.sc ** 2
        d = X.shape[1]
        best = None
        for l0 in (0.15, 0.4, 1.0):
            t0 = np.r_[0.0, np.full(d, math.log(l0)), math.log(1e-3)]
            bounds = [(math.log(1e-2), math.log(1e2))] + [(math.log(0.05), math.log(3.0))] * d + [(math.log(1e-6), math.log(1.0))]
            r = minimize(self.nll, t0, method="L-BFGS-B", bounds=bounds)
            if best is None or r.fun < best.fun:
                best = r
        self.set(best.x)

    def parts(self, t):
        d = self.X.shape[1]
        return math.exp(t[0]), np.exp(t[1:1 + d]), math.exp(t[1 + d])

    def nll(self, t):
        s2, ls, w = self.parts(t)
        K = s2 * matern52(self.X, self.X, ls) + np.diag(self.alpha + w + 1e-9)
        try:
            L = np.linalg.cholesky(K)
        except np.linalg.LinAlgError:
            return 1e10
        a = np.linalg.solve(L.T, np.linalg.solve(L, self.y))
        return 0.5 * self.y @ a + np.log(np.diag(L)).sum()

    def set(self, t):
        self.s2, self.ls, self.w = self.parts(t)
        K = self.s2 * matern52(self.X, self.X, self.ls) + np.diag(self.alpha + self.w + 1e-9)
        self.L = np.linalg.cholesky(K)
        self.a = np.linalg.solve(self.L.T, np.linalg.solve(self.L, self.y))

    def predict(self, Xs):
        """Mean and variance of the latent response (no noise) at Xs, in the units of y."""
        ks = self.s2 * matern52(Xs, self.X, self.ls)
        m = ks @ self.a
        v = np.linalg.solve(self.L, ks.T)
        var = np.maximum(self.s2 - (v * v).sum(0), 1e-12)
        return self.mu + self.sc * m, self.sc ** 2 * var

    @property
    def nugget(self):
        return self.w * self.sc ** 2


# ---------------------------------------------------------------- the design
def grid(d):
    if d == 1:
        return np.linspace(0, 1, 801)[:, None], [801]
    n = {2: 81, 3: 31}.get(d)
    if n:
        axes = np.meshgrid(*[np.linspace(0, 1, n)] * d, indexing="ij")
        return np.stack([a.ravel() for a in axes], 1), [n] * d
    rng = np.random.default_rng(0)
    return rng.random((40000, d)), None


def initial_design(vary, base_opts, n0):
    """Unit-box points: the base's values (they fill the packings), then a space-filling set."""
    d = len(vary)
    b = []
    for p in vary:
        v = base_opts.get("-" + p["name"])
        try:
            u = (float(v) - p["lo"]) / (p["hi"] - p["lo"])
        except (TypeError, ValueError):
            u = 0.5
        b.append(min(max(u, 0.0), 1.0))
    pts = [np.array(b)]
    if d == 1:
        cand = [np.array([u]) for u in np.linspace(0, 1, n0)]
    else:
        rng = np.random.default_rng(1)
        # Latin hypercube (centred strata, fixed seed) with the box's centre.
        cand = [np.full(d, 0.5)]
        perm = [rng.permutation(n0 - 1) for _ in range(d)]
        cand += [np.array([(perm[j][i] + 0.5) / (n0 - 1) for j in range(d)]) for i in range(n0 - 1)]
    for c in cand:
        if min(np.abs(c - q).max() for q in pts) > 0.05:
            pts.append(c)
    return pts


class Fit:
    def __init__(self, args, vary, targets, K):
        self.args, self.vary, self.targets, self.K = args, vary, targets, K
        self.lo = np.array([p["lo"] for p in vary])
        self.hi = np.array([p["hi"] for p in vary])
        self.G, self.shape = grid(len(vary))

    def values(self, u):
        return {p["name"]: float(self.lo[j] + u[j] * (self.hi[j] - self.lo[j])) for j, p in enumerate(self.vary)}

    def model(self, evals):
        """Surrogates and the posterior on the grid from the finished evaluations."""
        done = [e for e in evals if len(e["summaries"]) == self.K]
        Xall = np.array([e["u"] for e in done])
        self.res = {}
        logp = np.zeros(len(self.G))
        for t in self.targets:
            Y = np.array([[measured(s, t["name"]) for s in e["summaries"]] for e in done], float)
            keep = ~np.all(np.isnan(Y), axis=1) # an evaluation whose every packing failed to measure says nothing
            X, Y = Xall[keep], Y[keep]
            ym = np.nanmean(Y, 1)
            # Pooled between-packing variance of one packing, and of the mean of K.
            two = np.sum(~np.isnan(Y), 1) >= 2
            pv = float(np.nanvar(Y[two], 1, ddof=1).mean()) if self.K > 1 and two.any() else 0.0
            # The K packings are the same for every evaluation, so their offset is common to all
            # means: it is no noise between points (the GP's nugget, fitted, is) but an uncertainty
            # of the whole curve, which enters the likelihood below.
            gp = GP(X, ym, np.zeros(len(ym)))
            m, v = gp.predict(self.G)
            # The mean of K packings scatters about the mean of all packings by pv/K (with one packing
            # pv is unknown: the nugget, the scatter between neighbouring points, stands in for it).
            off = pv / self.K if self.K > 1 else gp.nugget
            tot = v + off + gp.nugget + t["sd"] ** 2
            logp += norm.logpdf(t["value"], m, np.sqrt(tot))
            z = np.abs(t["value"] - m) / np.sqrt(tot)
            self.res[t["name"]] = dict(gp=gp, m=m, v=v, tot=tot, off=off, pv=pv, X=X, Y=Y, zmin=float(z.min()),
                                       reach=(float((m - 2 * np.sqrt(tot - t["sd"] ** 2)).min()),
                                              float((m + 2 * np.sqrt(tot - t["sd"] ** 2)).max())))
        post = np.exp(logp - logp.max())
        self.post = post / post.sum()
        return self.res

    def reachable(self):
        return all(r["zmin"] < 3.0 for r in self.res.values())

    def next_point(self, evals):
        # Where the posterior has mass and the surrogate's own uncertainty is a large part of the
        # likelihood's: an evaluation there narrows the posterior most.
        share = np.zeros(len(self.G))
        for r in self.res.values():
            share = np.maximum(share, r["v"] / r["tot"])
        score = self.post * share
        for e in evals:  # never the same point twice
            score[np.abs(self.G - e["u"]).max(1) < 0.01] = 0
        return self.G[int(np.argmax(score))]

    def uncertain(self):
        return float(sum((self.post * r["v"] / r["tot"]).sum() for r in self.res.values()))

    def correlation(self):
        """Correlation matrix of the parameters under the posterior on the grid (unit box)."""
        m = (self.post[:, None] * self.G).sum(0)
        X = self.G - m
        cov = (self.post[:, None, None] * X[:, :, None] * X[:, None, :]).sum(0)
        sd = np.sqrt(np.maximum(np.diag(cov), 1e-300))
        return cov / np.outer(sd, sd)

    def marginals(self):
        out = []
        for j, p in enumerate(self.vary):
            if self.shape:
                n = self.shape[j]
                axes = tuple(i for i in range(len(self.vary)) if i != j)
                dens = self.post.reshape(self.shape).sum(axis=axes) if axes else self.post
                xs = np.linspace(0, 1, n)
            else:
                n = 41
                dens, _ = np.histogram(self.G[:, j], bins=n, range=(0, 1), weights=self.post)
                xs = (np.arange(n) + 0.5) / n
            dens = dens / dens.sum()
            cdf = np.cumsum(dens)
            q = lambda a: float(np.interp(a, cdf, xs))
            scale = lambda u: float(p["lo"] + u * (p["hi"] - p["lo"]))
            peak = dens.max()
            low_open, high_open = dens[0] >= 0.5 * peak, dens[-1] >= 0.5 * peak
            mode = scale(xs[int(np.argmax(dens))])
            mean = scale(float((dens * xs).sum()))
            if low_open and high_open:
                kind, interval, value = "unconstrained", [p["lo"], p["hi"]], None
            elif high_open:
                kind, interval, value = "lower bound", [scale(q(0.10)), p["hi"]], None
            elif low_open:
                kind, interval, value = "upper bound", [p["lo"], scale(q(0.90))], None
            else:
                kind, interval, value = "two-sided", [scale(q(0.05)), scale(q(0.95))], mode
            out.append(dict(name=p["name"], kind=kind, interval=interval, value=value, mode=mode, mean=mean,
                            xs=[scale(x) for x in xs], density=dens.tolist()))
        return out


# ---------------------------------------------------------------- outputs
def describe(m):
    lo, hi = m["interval"]
    if m["kind"] == "two-sided":
        return f"{m['name']} = {m['value']:.4g} (90 %: {lo:.4g} .. {hi:.4g})"
    if m["kind"] == "lower bound":
        return f"{m['name']} >= {lo:.4g} (90 %, one-sided: the response saturates up to the box's edge {hi:.4g})"
    if m["kind"] == "upper bound":
        return f"{m['name']} <= {hi:.4g} (90 %, one-sided: down to the box's edge {lo:.4g})"
    return f"{m['name']}: not constrained by the target over {lo:.4g} .. {hi:.4g}"


def ridge_note(fit, margs):
    """With several parameters: which the targets leave open, and a ridge of the posterior
    (strongly correlated parameters: the targets fix a combination, not each)."""
    if len(margs) < 2:
        return ""
    notes = [f"{m['name']} is not identifiable from these targets (its marginal posterior stays above half its peak at "
             + ("both edges" if m["kind"] == "unconstrained" else "an edge") + " of the box)" for m in margs if m["kind"] == "unconstrained"]
    c = fit.correlation()
    given = {t["name"] for t in fit.targets}
    more = [n for n in ("repose_angle", "runout_ratio", "final_height") if n not in given] + ([] if any(n.startswith("h(") for n in given) else ["--profile"])
    for i in range(len(margs)):
        for j in range(i + 1, len(margs)):
            if abs(c[i, j]) > 0.9:
                notes.append(f"{margs[i]['name']} and {margs[j]['name']} lie on a ridge of the posterior (correlation {c[i, j]:+.2f}): "
                             "the targets fix a combination of them better than each" + (f"; another target ({', '.join(more)}) would separate them" if more else ""))
    return "".join("; " + n for n in notes)


def write_opts(args, extra_pairs, margs, path, targets):
    lines = open(args.base).read().splitlines()
    fitted = {}
    for m in margs:
        if m["kind"] == "two-sided":
            fitted[m["name"]] = (m["value"], "posterior mode")
        elif m["kind"] == "lower bound":
            fitted[m["name"]] = (m["interval"][0], "one-sided: the 90 % lower bound; any value above it up to the box's edge fits as well")
        elif m["kind"] == "upper bound":
            fitted[m["name"]] = (m["interval"][1], "one-sided: the 90 % upper bound; any value below it fits as well")
        else:
            fitted[m["name"]] = (m["mode"], "not constrained: the posterior mode of a flat posterior")
    keys = {"-" + k for k in fitted}
    skip = {"-collapse_packing", "-summary", "-collapse_profile", "-collapse_speed", "-output_file", "-generator_seed"}
    out = []
    for l in lines:
        s = l.split("#")[0].split()
        out.append(f"# {l}    (fitted below)" if s and s[0] in keys else l)
    out.append("")
    out.append("# scripts/calibrate " + " ".join(f"--fit {t['name']}={t['value']}:{t['sd']}" for t in targets if "x" not in t)
               + (f" --profile {args.profile}" if args.profile else ""))
    for k, v in extra_pairs:
        if k not in skip:
            out.append(f"{k} {v}".rstrip())
    for k, (v, why) in fitted.items():
        out.append(f"# {why}")
        out.append(f"-{k} {v:.6g}")
    with open(path + ".part", "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(path + ".part", path)


def plot(fit, margs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d, nt = len(fit.vary), len(fit.targets)
    fig, axes = plt.subplots(nt + 1, d, figsize=(5 * d, 2.8 * (nt + 1)), squeeze=False, sharex="col")
    for j, p in enumerate(fit.vary):
        for i, t in enumerate(fit.targets):
            ax, r = axes[i][j], fit.res[t["name"]]
            xv = fit.lo[j] + r["X"][:, j] * (fit.hi[j] - fit.lo[j])
            for k in range(fit.K):
                ax.plot(xv, r["Y"][:, k], ".", color="0.6", ms=4, label="one packing" if k == 0 else None)
            ax.plot(xv, np.nanmean(r["Y"], 1), "o", color="C0", ms=5, label=f"mean of {fit.K}")
            if d == 1:
                xs = fit.lo[0] + fit.G[:, 0] * (fit.hi[0] - fit.lo[0])
                sd = np.sqrt(r["v"] + r["off"] + r["gp"].nugget)
                ax.plot(xs, r["m"], "C0-", lw=1, label="surrogate")
                ax.fill_between(xs, r["m"] - 1.645 * sd, r["m"] + 1.645 * sd, color="C0", alpha=0.2, label="90 % band")
            ax.axhspan(t["value"] - 1.645 * t["sd"], t["value"] + 1.645 * t["sd"], color="C3", alpha=0.2, label="target (90 %)")
            ax.axhline(t["value"], color="C3", lw=1)
            unit = t.get("unit", UNITS.get(t["name"], ""))
            ax.set_ylabel(f"{t['name']} ({unit})" if unit else t["name"])
            ax.legend(fontsize=6)
        ax, m = axes[nt][j], margs[j]
        dens = np.array(m["density"])
        ax.plot(m["xs"], dens / dens.max(), "k-", lw=1)
        ax.axvspan(m["interval"][0], m["interval"][1], color="C2", alpha=0.25, label=f"90 % ({m['kind']})")
        if m["value"] is not None:
            ax.axvline(m["value"], color="C2")
        ax.set_ylabel("posterior (max 1)")
        ax.set_xlabel(p["name"])
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------- main
def main(argv, env):
    extra = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1:]
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(prog="calibrate", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fit", action="append", default=[], metavar="NAME=VALUE[:SD]")
    ap.add_argument("--profile", metavar="FILE.csv[:SD]", help="a measured final profile x,h (m); SD in m, default 0.002")
    ap.add_argument("--profile_stations", type=int, default=6, help="heights of --profile fitted, from its start to its toe")
    ap.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI")
    ap.add_argument("--base", default=os.path.join(root, "share/options/collapse/quick.opts"))
    ap.add_argument("--packings", type=int, default=2)
    ap.add_argument("--budget", type=int, default=32, help="collapses at most (evaluations x packings)")
    ap.add_argument("--init", type=int, default=0, help="space-filling evaluations after the base's (default 4, 2 d + 2 for d > 1)")
    ap.add_argument("--jobs", type=int, default=max(1, os.cpu_count() or 1))
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--exe", default=os.path.join(root, "build/bin/ex5"))
    ap.add_argument("--mpiexec", default="mpiexec")
    ap.add_argument("--out", default="calibration-fit")
    args = ap.parse_args(argv)
    targets = [parse_target(s) for s in args.fit]
    if args.profile:
        if args.profile_stations < 2:
            fail("--profile_stations must be >= 2")
        targets += profile_targets(args.profile, args.profile_stations)
    if not targets:
        fail("nothing to fit: give --fit NAME=VALUE[:SD] or --profile FILE.csv")
    vary = [parse_vary(s) for s in args.vary]
    if len({t["name"] for t in targets}) != len(targets):
        fail("a summary is named twice in --fit")
    if len({p["name"] for p in vary}) != len(vary):
        fail("a parameter is named twice in --vary")
    K = args.packings
    if K < 1:
        fail("--packings must be >= 1")
    for f, what in ((args.exe, "--exe"), (args.base, "--base")):
        if not os.path.isfile(f):
            fail(f"{what} {f} does not exist")
    if not os.access(args.exe, os.X_OK):
        fail(f"--exe {args.exe} is not executable")
    extra_pairs = split_extra(extra)
    clash = [k for k, _ in extra_pairs if k.lstrip("-") in {p["name"] for p in vary} or k == "-generator_seed"]
    if clash:
        fail(f"{', '.join(clash)} after -- would override what the fit sets; remove it")
    d = len(vary)
    n0 = args.init or (4 if d == 1 else 2 * d + 2)
    if args.budget // K < 3:
        fail(f"--budget {args.budget} with {K} packing(s) allows {args.budget // K} evaluation(s); at least 3 are needed")
    n0 = min(n0, args.budget // K - 1)
    args.base, args.exe, args.out = os.path.abspath(args.base), os.path.abspath(args.exe), os.path.abspath(args.out)
    os.makedirs(args.out, exist_ok=True)

    # A rerun continues only the same fit.
    config = {"vary": vary, "base": args.base, "packings": K, "extra": extra}
    cpath = os.path.join(args.out, "config.json")
    if os.path.exists(cpath):
        old = json.load(open(cpath))
        if old != config:
            fail(f"{args.out} holds evaluations of another fit ({cpath}: other --vary, --base, --packings or extra options); use another --out")
    base_opts = dict(read_opts(args.base))
    t0 = time.time()
    edir = os.path.join(args.out, "evals")
    evals = []
    if os.path.isdir(edir):
        for name in sorted(os.listdir(edir)):
            pj = os.path.join(edir, name, "point.json")
            if os.path.exists(pj):
                pt = json.load(open(pj))
                evals.append({"dir": os.path.join(edir, name), "u": np.array(pt["u"]), "values": pt["values"], "summaries": []})
    if not evals:
        check_base(args, vary, extra, env)  # before any collapse
    with open(cpath, "w") as f:
        json.dump(config, f, indent=1)

    fit = Fit(args, vary, targets, K)
    ran = [0]

    def add(u):
        e = {"dir": os.path.join(edir, f"e{len(evals):03d}"), "u": np.asarray(u, float), "values": fit.values(u), "summaries": []}
        os.makedirs(e["dir"], exist_ok=True)
        with open(os.path.join(e["dir"], "point.json"), "w") as f:
            json.dump({"u": e["u"].tolist(), "values": e["values"]}, f, indent=1)
        evals.append(e)
        return e

    def complete(batch):
        """Runs every missing packing of the evaluations in batch, --jobs at a time."""
        jobs = [(e, k) for e in batch for k in range(1, K + 1)]
        with cf.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
            res = list(ex.map(lambda ek: run_one(args, ek[0], ek[1], extra, env), jobs))
        for (e, k), (s, how) in zip(jobs, res):
            if s is None:
                fail(f"evaluation {os.path.basename(e['dir'])} {e['values']} packing {k}: {how}")
            ran[0] += how == "ran"
        for e in batch:
            e["summaries"] = [add_profile(json.load(open(os.path.join(e["dir"], f"p{k}", "summary.json"))),
                                          os.path.join(e["dir"], f"p{k}", "profile.csv"), targets) for k in range(1, K + 1)]
            print(f"{os.path.basename(e['dir'])}: " + ", ".join(f"{k} {v:.4g}" for k, v in e["values"].items()) + " -> " +
                  ", ".join(f"{t['name']} {np.mean([s[t['name']] for s in e['summaries']]):.4g}" for t in targets), flush=True)

    # Evaluations of an earlier run first (the first fills the packings, alone).
    if evals:
        complete(evals[:1])
        complete(evals[1:])
    else:
        pts = initial_design(vary, base_opts, n0)
        complete([add(pts[0])])  # fills packing-1 .. packing-K at the base's values
        complete([add(u) for u in pts[1:]])
    reason = "budget"
    while True:
        fit.model(evals)
        if not fit.reachable():
            reason = "unreachable"
            break
        if (len(evals) + 1) * K > args.budget:
            break
        if len(evals) >= n0 + 3 and fit.uncertain() < 0.02:
            reason = "converged"
            break
        complete([add(fit.next_point(evals))])
    margs = fit.marginals()
    report(args, fit, evals, margs, targets, reason, extra_pairs, ran[0], time.time() - t0)


def report(args, fit, evals, margs, targets, reason, extra_pairs, ran, wall):
    ok = reason != "unreachable"
    tres = []
    for t in targets:
        r = fit.res[t["name"]]
        tres.append({**t, "reachable_range": list(r["reach"]), "packing_sd": math.sqrt(r["pv"]) if fit.K > 1 else None,
                     "surrogate_nugget_sd": math.sqrt(r["gp"].nugget), "closest_z": r["zmin"]})
    one = lambda xs: xs[0] if len(xs) == 1 else xs
    res = {
        "parameter": one([p["name"] for p in fit.vary]),
        "value": one([m["value"] for m in margs]) if ok else None,
        "interval": one([m["interval"] for m in margs]) if ok else None,
        "one_sided": one([m["kind"] in ("lower bound", "upper bound") for m in margs]) if ok else None,
        "kind": one([m["kind"] for m in margs]) if ok else "unreachable",
        "posterior_mode": one([m["mode"] for m in margs]), "posterior_mean": one([m["mean"] for m in margs]),
        "identifiable": one([m["kind"] == "two-sided" for m in margs]) if ok else None,
        "posterior_correlation": fit.correlation().tolist() if len(fit.vary) > 1 else None,
        "reachable": ok, "stopped": reason,
        "evaluations": sum(len(e["summaries"]) for e in evals), "collapses_run_now": ran, "packings": fit.K,
        "box": {p["name"]: [p["lo"], p["hi"]] for p in fit.vary},
        "target": one(tres), "base": args.base, "extra": [f"{k} {v}".strip() for k, v in extra_pairs], "wall_seconds": wall,
        "points": [{"folder": os.path.relpath(e["dir"], args.out), "values": e["values"],
                    "summaries": [{k: s.get(k) for k in [t["name"] for t in targets] + ["repose_fit_r2", "runout_ratio", "final_height", "at_rest", "n_particles"]}
                                  for s in e["summaries"]]} for e in evals],
    }
    if not ok:
        msgs = []
        for t in tres:
            lo, hi = t["reachable_range"]
            if not (lo - 2 * t["sd"] <= t["value"] <= hi + 2 * t["sd"]) or t["closest_z"] >= 3:
                side = "above" if t["value"] > hi else "below"
                msgs.append(f"{t['name']} = {t['value']} is {side} anything the box reaches ({lo:.4g} .. {hi:.4g} over "
                            + ", ".join(f"{p['name']} {p['lo']:g}..{p['hi']:g}" for p in fit.vary) + ")")
        res["message"] = "; ".join(msgs) or "no point of the box gives all targets at once"
    else:
        res["message"] = "; ".join(describe(m) for m in margs) + ridge_note(fit, margs)
    with open(os.path.join(args.out, "fit.json.part"), "w") as f:
        json.dump(res, f, indent=1)
    os.replace(os.path.join(args.out, "fit.json.part"), os.path.join(args.out, "fit.json"))
    plot(fit, margs, os.path.join(args.out, "fit.png"))
    if ok:
        write_opts(args, extra_pairs, margs, os.path.join(args.out, "calibrated.opts"), targets)
    elif os.path.exists(os.path.join(args.out, "calibrated.opts")):
        os.remove(os.path.join(args.out, "calibrated.opts"))
    print(f"{res['evaluations']} collapses ({ran} run now) over {len(evals)} evaluations of {fit.K} packing(s); stopped: {reason}")
    print(("unreachable: " if not ok else "") + res["message"])
    print(f"written: {os.path.join(args.out, 'fit.json')}, fit.png" + (", calibrated.opts" if ok else ""))
    if not ok:
        raise SystemExit(3)
