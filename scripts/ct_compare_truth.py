#!/usr/bin/python3
"""Compares a reef-ct summary with a reef-ctgen truth file.

  scripts/ct_compare_truth.py SUMMARY.json TRUTH.json [--tol-volume 0.02 --tol-porosity 0.02]

Matches particles by apparent centroid, prints per-particle errors and the worst ones,
and exits non-zero if a placed particle is missed, found twice, or a tolerance is broken."""
import argparse
import json
import sys

import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("summary")
ap.add_argument("truth")
ap.add_argument("--tol-volume", type=float, default=0.02)
ap.add_argument("--tol-porosity", type=float, default=0.02)
a = ap.parse_args()
S = json.load(open(a.summary))["particles"]
T = json.load(open(a.truth))["particles"]
seen = {}
worst = {"solid": 0.0, "apparent": 0.0, "porosity": 0.0}
ok = len(S) == len(T)
print("found %d particles, placed %d" % (len(S), len(T)))
for p in S:
    c = np.array(p["centroid"])
    t = min(T, key=lambda q: np.linalg.norm(np.array(q["centroid"]) - c))
    d = np.linalg.norm(np.array(t["centroid"]) - c)
    seen[t["label"]] = seen.get(t["label"], 0) + 1
    es = p["solid_volume"] / t["solid_volume"] - 1
    ea = p["apparent_volume"] / t["apparent_volume"] - 1
    ep = p["porosity"] - t["porosity"]
    worst["solid"] = max(worst["solid"], abs(es))
    worst["apparent"] = max(worst["apparent"], abs(ea))
    worst["porosity"] = max(worst["porosity"], abs(ep))
    print("%4d -> %4d %-5s d=%.1e m solid %+.4f apparent %+.4f porosity %.4f (truth %.4f) a_yx %.3f a_zx %.3f S %.3f R %.3f" %
          (p["label"], t["label"], t["type"], d, es, ea, p["porosity"], t["porosity"], p["a_yx"], p["a_zx"], p["sphericity"], p["roundness"]))
    ok = ok and d < 0.5e-3
ok = ok and all(v == 1 for v in seen.values()) and len(seen) == len(T)
print("worst: solid %.4f apparent %.4f porosity %.4f" % (worst["solid"], worst["apparent"], worst["porosity"]))
ok = ok and worst["solid"] <= a.tol_volume and worst["apparent"] <= a.tol_volume and worst["porosity"] <= a.tol_porosity
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
