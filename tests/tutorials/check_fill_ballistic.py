"""The fill's closed-form fall (-collapse_fill_ballistic) on the tiny column of spheres:
each pack is the pack the step-by-step fill draws (same grains per pack), moved down to
one bounding radius above the grains at the speed of its free fall under (1 - local
damping) g; the fill takes fewer steps and makes the same packing (grain count, H_i, solid
fraction) within a few percent; a fill started one way is not continued the other (nor with
another -generator_overlap), and
a stopped ballistic fill continues to the uninterrupted run's collapse bit for bit; a
gravity or an initial velocity the closed form does not cover is refused by name.

usage: check_fill_ballistic.py EX5
"""
import json
import math
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import TINY_COLLAPSE, check, close, finish, run  # noqa: E402

ex5 = sys.argv[1]
ALPHA, G = 0.3, 9.81  # TINY_COLLAPSE's -integrator_local_damping and gravity
PHYSICS = ["n_particles", "initial_height", "final_height", "runout_length", "repose_angle", "rest_time",
           "steps", "mass_initial", "contact_pairs", "solid_fraction"]

with tempfile.TemporaryDirectory() as d:
    def ex5run(name, extra, expect_ok=True, packing=None):
        s = os.path.join(d, name + ".json")
        args = TINY_COLLAPSE + ["-summary", s] + (["-collapse_packing", packing] if packing else []) + extra
        rc, out = run(ex5, args + ["-options_left_error"], check=expect_ok)
        return (json.load(open(s)) if expect_ok and os.path.exists(s) else None), rc, out

    def packs(out):
        return [int(m) for m in re.findall(r"^fill: pack \d+ \+(\d+) grains", out, re.M)]

    a, _, out_a = ex5run("steps", [])
    b, _, out_b = ex5run("ballistic", ["-collapse_fill_ballistic"])
    pa, pb = packs(out_a), packs(out_b)
    n = min(len(pa), len(pb))
    check("the same packs drawn (grains per pack)", n >= 4 and pa[:n] == pb[:n], f"{pa} / {pb}")
    falls = [(float(x), float(v)) for x, v in re.findall(r"fell ([0-9.]+) m in closed form to ([0-9.]+) m/s", out_b)]
    check("packs fell in closed form", len(falls) >= 3, str(falls))
    worst = max(abs(v - math.sqrt(2 * (1 - ALPHA) * G * x)) for x, v in falls)
    check("landing speed sqrt(2 (1 - alpha) g dz)", worst <= 0.006 + 0.02 * max(v for _, v in falls), f"worst {worst:.4f} m/s")
    check("falls shrink as the column grows", all(f1[0] >= f2[0] for f1, f2 in zip(falls, falls[1:])), str([x for x, _ in falls]))
    fa, fb = a["phases"]["fill"]["steps"], b["phases"]["fill"]["steps"]
    check("the fill takes at most 70 % of the steps", fb <= 0.7 * fa, f"{fb} against {fa} steps")
    close("grains in the column", b["n_initial"], a["n_initial"], rtol=0.05)
    close("H_i", b["initial_height"], a["initial_height"], atol=0.0015)
    close("solid fraction", b["solid_fraction"], a["solid_fraction"], atol=0.03)
    check("solid fraction of a random packing of spheres (0.45..0.66)", 0.45 <= b["solid_fraction"] <= 0.66, f"{b['solid_fraction']:.3f}")
    check("nothing lost", b["lost"] == 0 and b["at_rest"], f"lost {b['lost']}")

    # A ballistic fill stopped at its first pack boundary: not continued step by step, and
    # continued ballistic it makes the uninterrupted run's collapse bit for bit.
    pk = os.path.join(d, "pk.h5")
    _, rc, out = ex5run("part", ["-collapse_fill_ballistic", "-collapse_wall_limit", "0"], expect_ok=False, packing=pk)
    check("the wall limit stopped the fill", "fill: -collapse_wall_limit" in out and os.path.exists(pk + ".fill.json"), out[-300:])
    _, rc, out = ex5run("other", [], expect_ok=False, packing=pk)
    check("continued step by step: refused", rc != 0 and "-collapse_fill_ballistic" in out and "fill: pack" not in out, out[-400:])
    # The generator's own settings are part of the fill too (-generator_overlap, docs/collapse.md).
    _, rc, out = ex5run("boxes", ["-collapse_fill_ballistic", "-generator_overlap", "box"], expect_ok=False, packing=pk)
    check("continued with boxes apart: refused, naming -generator_overlap sphere", rc != 0 and "-generator_overlap sphere" in out and "fill: pack" not in out, out[-400:])
    c, _, out = ex5run("rest", ["-collapse_fill_ballistic"], packing=pk)
    check("continued from the pack boundary", "fill: continuing" in out, out[:400])
    diff = [k for k in PHYSICS if c[k] != b[k]]
    check("continued = uninterrupted, bit for bit", not diff, ", ".join(f"{k}: {c[k]} vs {b[k]}" for k in diff))

    # What the closed form does not cover is refused before any step.
    for extra, words in ((["-gravity", "0.5,0,-9.81"], ["-collapse_fill_ballistic needs gravity along -z", "0.5"]),
                         (["-generator_velocity", "0,0,0.2"], ["-collapse_fill_ballistic needs the packs' initial velocity", "-generator_velocity"])):
        _, rc, out = ex5run("bad", ["-collapse_fill_ballistic"] + extra, expect_ok=False)
        check(f"refused: {' '.join(extra)}", rc != 0 and all(w in out for w in words) and "fill: pack" not in out, out[-300:])
finish()
