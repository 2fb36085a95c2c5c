"""ex1 single-contact test (paper Fig. 20) with level-set grains and the feng law.

Expected values come from the closed form of docs/levelset.md: in the
paraboloid limit of two surfaces whose gap grows as r1^2/(2 R1) + r2^2/(2 R2)
along the principal directions, the area at depth >= u is
2 pi sqrt(R1 R2) (delta - u), so the node sum of the feng potential gives

    F(delta) = (4 sqrt(R1 R2) / d) kn delta S(delta),  S = X / sqrt(1 + X^2),  X = cs delta / d

(d the equivalent size of the grain that carries the nodes). Two equal spheres:
R1 = R2 = R/2, 4 sqrt(R1 R2)/d = 1. Two equal ellipsoids (a, b, c) touching at
the tips of their c axes: the radii of curvature there are a^2/c and b^2/c,
so R1 R2 = (a^2/2c)(b^2/2c) and the factor is 2ab/(c d). The same tip on a
plane: R1 R2 = (a^2/c)(b^2/c), factor 4ab/(c d).

ex1 fits F = k delta + b by least squares over every step in contact; the
expected k is the same least-squares fit of the model curve over the same
overlaps (it is a little above the asymptotic slope because of the sigmoid)."""
import csv
import math
import os
import sys
import tempfile

from reeftest import summary, close, check, finish

exe, case, root = sys.argv[1], sys.argv[2], sys.argv[3]
kn, cs = 2e4, 100.0


def fit(x, y):
    n = len(x)
    sx, sy = sum(x), sum(y)
    sxx = sum(v * v for v in x)
    sxy = sum(a * b for a, b in zip(x, y))
    k = (n * sxy - sx * sy) / (n * sxx - sx * sx)
    b = (sy - k * sx) / n
    ym = sy / n
    ssr = sum((yi - (k * xi + b)) ** 2 for xi, yi in zip(x, y))
    sst = sum((yi - ym) ** 2 for yi in y)
    return k, b, 1 - ssr / sst


def model(delta, d, factor):
    X = cs * delta / d
    return factor * kn * delta * X / math.sqrt(1 + X * X)


with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "f.csv")
    if case == "sphere_particle":  # share/options/ex1_ls.opts: LS spheres of 0.96 cm, 24 cells, 6,000 nodes
        R = 0.0048
        s = summary(exe, ["-options_file", os.path.join(root, "share/options/ex1_ls.opts"), "-csv", path])
        close("equivalent size = 2 R", s["equivalent_size"], 2 * R, rtol=5e-3)
        factor = 1.0
    elif case in ("ellipsoid_particle", "ellipsoid_wall"):
        a, b, c = 0.006, 0.004, 0.003
        target = case.split("_")[1]
        s = summary(exe, ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", f"{a},{b},{c}",
                          "-shape_ls_cells", 16, "-shape_ls_nodes", 6000, "-contact_type", "feng", "-contact_kn", kn,
                          "-contact_cs", cs, "-contact_mu", 0, "-push_axis", "z", "-push_depth", 0.05,
                          "-push_target", target, "-csv", path])
        close("equivalent size = 2 (abc)^(1/3)", s["equivalent_size"], 2 * (a * b * c) ** (1 / 3), rtol=5e-3)
        factor = (2 if target == "particle" else 4) * a * b / (c * s["equivalent_size"])
    else:
        raise SystemExit(f"unknown case {case}; valid: sphere_particle, ellipsoid_particle, ellipsoid_wall")
    with open(path) as f:
        rows = [(float(r["overlap_m"]), float(r["force_N"])) for r in csv.DictReader(f)]

d = s["equivalent_size"]
ov = [r[0] for r in rows]
fo = [r[1] for r in rows]
kexp, bexp, r2exp = fit(ov, [model(x, d, factor) for x in ov])
print(f"model: k = {kexp:.6g} N/m (asymptotic slope {factor * kn:.6g}), intercept {bexp:.4g} N, r2 {r2exp:.6f}")
# Tolerance 5 %: the grid interpolant of a distance lies below the exact one by
# O(h^2/R), so shallow nodes are a little shallower (docs/levelset.md).
close("stiffness fit against the closed form", s["stiffness_fit"], kexp, rtol=0.05)
if case == "sphere_particle":
    close("stiffness fit against -contact_kn", s["stiffness_fit"], kn, rtol=0.05)
close("r2 of the force-overlap line", s["r2"], r2exp, atol=2e-3)
check("force-overlap close to linear", s["r2"] > 0.98, f"(r2 {s['r2']:.6f})")
k2, _, _ = fit(*zip(*[(x, y) for x, y in rows if x >= 0.02 * d]))
kx2, _, _ = fit(*zip(*[(x, model(x, d, factor)) for x in ov if x >= 0.02 * d]))
# The paraboloid limit overstates the contact area of an ellipsoid cap by a
# fraction of about h/(2c) (cap area pi a b (2h/c - h^2/c^2)): 3.5 % at the
# deepest point here, so the ellipsoids' tail slope gets 7 %.
close("slope beyond 2 % of the size", k2, kx2, rtol=0.05 if case == "sphere_particle" else 0.07)
# The force at the deepest point carries the same paraboloid overstatement as the tail slope
# (ellipsoids 7 %); the node set is a stratified random draw on the surface, which moves it by
# about 1 % from one draw to another.
close("max force", s["max_force"], model(s["max_overlap"], d, factor), rtol=0.05 if case == "sphere_particle" else 0.07)
finish()
