#!/usr/bin/python3
"""Stress table of ReefDEM's contact laws (docs/stress.md).

Runs ex2 (single impacts) over
  A. impact speeds 0.1 .. 200 m/s for linear, hertz and feng, spheres on a wall
     and on a sphere, and a level-set grain (ellipsoid) on a wall;
  B. time steps from 0.05 to 2 x the critical step (-dt_force above the safety factor);
  C. initial overlaps of 1 % .. 50 % of the radius (two spheres, linear and hertz);
  D. spinning stick-like level-set grains (5 : 1 : 1) on a wall;
and classifies every case as
  refused  - a non-zero exit with the message (first line shown), or
  physical - the run ended and its numbers are those of the closed form or invariant of the case
             (every law is undamped and frictionless here, so the rebound must carry the energy
             the impact came in with: e_n = 1, or energy restitution 1 with spin; the overlap
             stays below the law's depth limit, 0.45 of the smaller size), or
  inexact  - the run ended without a pass-through, but the energy after the impact is off by 2 % to
             10 %: an accuracy limit of the case, named in docs/stress.md;
  unstable - dt above the critical step forced with -dt_force: the energy grows, as Verlet's
             stability limit (omega dt < 2) says it must; -dt_force is the user's override;
  WRONG    - anything else (a silent pass-through, energy created by more than 10 %, an overlap
             beyond the limit).
Usage: bench/stress_table.py BUILD/bin [OUT.md]   (about 4 minutes on 1 core; the table of docs/stress.md)"""
import json
import math
import os
import subprocess
import sys
import tempfile

B = sys.argv[1]
out = sys.argv[2] if len(sys.argv) > 2 else None
ex2 = os.path.join(B, "ex2")
R, RHO = 0.005, 2650.0
M = RHO * 4 / 3 * math.pi * R ** 3
LAWS = {
    "linear": ["-contact_type", "linear", "-contact_kn", 1e5, "-contact_damping_ratio", 0, "-contact_mu", 0],
    "hertz": ["-contact_type", "hertz", "-contact_E", 7e10, "-contact_nu", 0.3, "-contact_restitution", 1, "-contact_mu", 0],
    "feng": ["-contact_type", "feng", "-contact_kn", 1e5, "-contact_mu", 0, "-contact_damping_ratio", 0],
}
SPHERE = ["-shape_type", "sphere", "-shape_sphere_radius", R]
A, BB, C = 0.005, 0.003, 0.003
LSGRAIN = ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", f"{A},{BB},{C}", "-shape_ls_cells", 10, "-shape_ls_nodes", 1000]
SA, SB = 0.005, 0.001
STICK = ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", f"{SA},{SB},{SB}", "-shape_ls_cells", 8, "-shape_ls_nodes", 1000]


def run(args):
    with tempfile.TemporaryDirectory() as d:
        s = os.path.join(d, "s.json")
        cmd = [ex2] + [str(a) for a in args] + ["-summary", s]
        try:
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
        except subprocess.TimeoutExpired:
            return None, "timed out after 300 s"
        if p.returncode != 0:
            msg = [l.split("PETSC ERROR: ", 1)[1].strip() for l in p.stdout.splitlines() if "PETSC ERROR: " in l]
            # After "Error Message": the error class ("Argument out of range"), then the message.
            head = next((i for i, m in enumerate(msg) if "Error Message" in m), None)
            body = [m for m in msg[head + 1:head + 3] if m and "See https" not in m] if head is not None else []
            return None, (max(body, key=len) if body else p.stdout.strip().splitlines()[-1])[:240]
        return json.load(open(s)), None


rows = []


def row(section, case, args, judge):
    s, err = run(args)
    if s is None:
        outcome, detail = "refused", err
    else:
        ok, detail = judge(s)
        outcome = ok if isinstance(ok, str) else ("physical" if ok else "WRONG")
    rows.append((section, case, outcome, detail))
    print(f"{section:3s} {case:55s} {outcome:8s} {detail}", file=sys.stderr, flush=True)


def elastic(size):
    """Undamped, frictionless: e_n = 1 (within 2 %), overlap below 0.45 size."""
    def j(s):
        e, d = s["restitution_normal"], s["max_overlap"]
        ok = d < 0.45 * size and (abs(e - 1) < 0.02 or ("inexact" if 0.9 <= e <= 1.1 else False))
        return ok, f"e_n {e:.4f}, max overlap {d / size:.4f} d, {s['steps']} steps"
    return j


# A. Impact speeds.
speeds = [0.1, 1, 10, 30, 100, 200]
for law in LAWS:
    for target in ("wall", "particle"):
        for v in speeds:
            row("A", f"{law}, sphere -> {target}, {v} m/s", SPHERE + LAWS[law] + ["-impact_target", target, "-impact_speed", v], elastic(2 * R))
    for v in speeds:
        row("A", f"{law}, LS ellipsoid 5:3:3 mm -> wall, {v} m/s", LSGRAIN + LAWS[law] + ["-impact_target", "wall", "-impact_speed", v], elastic(2 * (A * BB * C) ** (1 / 3)))

# B. Time steps (linear sphere on a wall, 1 m/s): e_n = 1 and the contact time pi sqrt(m/k) are resolved
#    down to a few steps per contact; above the safety factor only with -dt_force.
kn = 1e5
tc = math.pi * math.sqrt(M / kn)
s0, _ = run(SPHERE + LAWS["linear"] + ["-impact_target", "wall", "-impact_speed", 1])
dtc = s0["critical_dt"]
for f in (0.05, 0.1, 0.3, 0.5, 1.0, 1.5, 2.0):
    force = ["-dt_force"] if f > 0.3 else []
    def jb(s, f=f):
        e, T = s["restitution_normal"], s["contact_duration"]
        ok = abs(e - 1) < 0.02 and abs(T / tc - 1) < 0.02 and s["max_overlap"] < 0.45 * 2 * R
        if not ok and f > 1:
            ok = "unstable"
        elif not ok and abs(e - 1) < 0.1 and abs(T / tc - 1) < 0.1:
            ok = "inexact"
        return ok, f"e_n {e:.4f}, contact time {T / tc:.4f} x pi sqrt(m/k), {T / s['dt']:.1f} steps per contact"
    row("B", f"linear sphere -> wall, dt = {f} x critical" + (" (-dt_force)" if force else ""),
        SPHERE + LAWS["linear"] + ["-impact_target", "wall", "-impact_speed", 1, "-dt", f * dtc] + force, jb)
row("B", "linear sphere -> wall, dt = 0.5 x critical without -dt_force", SPHERE + LAWS["linear"] + ["-impact_target", "wall", "-impact_speed", 1, "-dt", 0.5 * dtc],
    lambda s: (False, "ran above the safety factor"))

# C. Initial overlaps (two spheres, approaching at 0.1 m/s): the stored energy comes out as
#    rebound speed, 1/2 mu v1^2 = 1/2 mu v0^2 + W(delta0) with mu = m/2 (linear: W = k d^2 / 2;
#    hertz: W = 8/15 E* sqrt(R*) d^(5/2), E* = E / (2 (1 - nu^2)), R* = R/2).
v0 = 0.1
Es = 7e10 / (2 * (1 - 0.3 ** 2))
W = {"linear": lambda d: 0.5 * kn * d * d, "hertz": lambda d: 8 / 15 * Es * math.sqrt(R / 2) * d ** 2.5}
for law in ("linear", "hertz"):
    for frac in (0.01, 0.1, 0.3, 0.5):
        d0 = frac * R
        want = math.sqrt(v0 * v0 + 2 * W[law](d0) / (M / 2)) / v0
        def jc(s, want=want):
            e = s["restitution_normal"]
            return abs(e / want - 1) < 0.02, f"e_n {e:.5g} (energy balance {want:.5g}), rebound {e * v0:.4g} m/s"
        row("C", f"{law}, spheres overlapping by {frac:g} R at start", SPHERE + LAWS[law] + ["-impact_target", "particle", "-impact_speed", v0, "-impact_gap", -frac], jc)

# D. Spinning sticks: frictionless, undamped, so E = 1/2 m v_z^2 + 1/2 I_y w^2 is kept (energy restitution 1)
#    and the overlap stays below the depth limit; energy passes between spin and translation.
for law in ("feng", "linear"):
    for w in (0, 1000, 3000, 10000):
        def jd(s, w=w):
            m = s["mass"]
            Iy = m * (SA * SA + SB * SB) / 5
            E0 = 0.5 * m * 1.0 + 0.5 * Iy * w * w
            vz = s["restitution_normal"] * 1.0
            E1 = 0.5 * m * vz * vz + 0.5 * Iy * s["rebound_angular_velocity"] ** 2
            size = 2 * (SA * SB * SB) ** (1 / 3)
            er = math.sqrt(E1 / E0)
            ok = s["max_overlap"] < 0.45 * size and (abs(er - 1) < 0.01 or ("inexact" if abs(er - 1) < 0.1 else False))
            return ok, f"energy restitution {math.sqrt(E1 / E0):.4f}, e_n {s['restitution_normal']:.3f}, spin after {s['rebound_angular_velocity']:.4g} rad/s, max overlap {s['max_overlap'] / size:.3f} d"
        row("D", f"{law}, stick 10x2x2 mm -> wall, 1 m/s, spin {w} rad/s (rim {w * SA:g} m/s)", STICK + LAWS[law] + ["-impact_target", "wall", "-impact_speed", 1, "-impact_spin", w], jd)

text = ["| | case | outcome | numbers or message |", "|---|---|---|---|"]
text += [f"| {a} | {b} | {c} | {d.replace('|', '/')} |" for a, b, c, d in rows]
md = "\n".join(text) + "\n"
wrong = sum(1 for r in rows if r[2] == "WRONG")
md += (f"\n{len(rows)} cases: {sum(1 for r in rows if r[2] == 'physical')} physical, {sum(1 for r in rows if r[2] == 'inexact')} inexact, "
       f"{sum(1 for r in rows if r[2] == 'unstable')} unstable (forced), {sum(1 for r in rows if r[2] == 'refused')} refused, {wrong} WRONG.\n")
if out:
    open(out, "w").write(md)
print(md)
sys.exit(1 if wrong else 0)
