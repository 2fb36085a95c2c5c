"""ex2 stress impacts of an elongated level-set grain on a wall with the feng law.

The grain is an ellipsoid a : b : c = 1 : 0.4 : 0.4 (semi-axes 5, 2, 2 mm), long
axis x, falling along -z and spinning about y; frictionless and undamped, so
the motion after the impact must carry the energy it came in with:

    E = 1/2 m v_z^2 + 1/2 I_y w_y^2,   I_y = m (a^2 + c^2) / 5

(by the mirror symmetry y -> -y the spin stays about y and the wall force
along z gives no v_x). With spin, energy passes between rotation and
translation, so the normal restitution alone may exceed 1; what is bounded is
the energy restitution sqrt(E1/E0) <= 1.

Without spin the grain lands on its side. There the wall meets a surface with
radii of curvature a^2/c and b^2/c, so (docs/levelset.md, paraboloid limit)
F(delta) = f kn delta S(delta), f = 4 sqrt(a^2 b^2 / c^2) / d, with potential
W = f kn (d/cs)^2 (X sqrt(1+X^2) - asinh X) / 2, X = cs delta/d. The maximum
overlap solves W(delta) = m v^2 / 2 and the peak force is F(delta_max); the
contact time is the period of m delta'' = -F(delta), integrated here."""
import math
import sys

from reeftest import summary, close, check, finish

exe, case = sys.argv[1], sys.argv[2]
a, b, c = 0.005, 0.002, 0.002
kn, cs = 1e4, 100.0
cases = {  # speed (m/s), spin (rad/s)
    "broadside": (1.0, 0.0),
    "spin": (0.5, 300.0),
    "spin_fast": (3.0, 1000.0),
    "spin_violent": (5.0, 3000.0),
}
if case not in cases:
    raise SystemExit(f"unknown case {case}; valid: {', '.join(cases)}")
v, w = cases[case]
s = summary(exe, ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", f"{a},{b},{c}",
                  "-shape_ls_cells", 10, "-shape_ls_nodes", 2000, "-contact_type", "feng", "-contact_kn", kn,
                  "-contact_cs", cs, "-contact_mu", 0, "-contact_damping_ratio", 0,
                  "-impact_target", "wall", "-impact_speed", v, "-impact_spin", w])

m = s["mass"]
d = 2 * (a * b * c) ** (1 / 3)
close("mass = rho 4/3 pi a b c", m, 2650 * 4 / 3 * math.pi * a * b * c, rtol=0.01)
Iy = m * (a * a + c * c) / 5
E0 = 0.5 * m * v * v + 0.5 * Iy * w * w
vn1 = s["restitution_normal"] * v
E1 = 0.5 * m * vn1 * vn1 + 0.5 * Iy * s["rebound_angular_velocity"] ** 2
print(f"E0 {E0:.6g} J, E1 {E1:.6g} J, energy restitution {math.sqrt(E1 / E0):.6f}, e_n {s['restitution_normal']:.6f}")
check("the grain leaves the wall", vn1 > 0, f"(v_z after {vn1:.4g} m/s)")
# 2e-3: measured 1e-5 to 3e-4. Verlet's error at 1 % of the critical step is far
# smaller; the rest is the coarse grid's small spin about x and z (the nodes are
# not exactly mirror-symmetric), which I_y w_y^2 does not count.
close("energy after the impact (no damping, no friction)", E1, E0, rtol=2e-3)
check("energy restitution <= 1 within 1e-3", math.sqrt(E1 / E0) <= 1.001)
check("overlap stays below 45 % of the size (feng's depth limit)", s["max_overlap"] < 0.45 * d, f"({s['max_overlap'] / d:.4f} d)")
check("no tangential velocity without friction", abs(s["restitution_tangential"]) < 1e-12)
# Frictionless: the wall pushes along +z only, at a contact point at most a (the half length) from
# the centre, so the spin changes by the impulse's moment: |I_y dw| <= a m dv_z, and dv_z > 0
# (ex2 reports |w| after the impact; ||w1| - |w0|| <= |w1 - w0| keeps the bound valid).
dvz = vn1 + v
dw = s["rebound_angular_velocity"] - w
check("the wall's impulse points away from it", dvz > 0, f"(dv_z {dvz:.4g} m/s)")
check("spin change bounded by the impulse's moment, |I_y dw| <= a m dv_z", abs(Iy * dw) <= a * m * dvz * (1 + 1e-6),
      f"(|I_y dw| {abs(Iy * dw):.4g}, a m dv_z {a * m * dvz:.4g})")
if w == 0:
    # 1 %: the 10-cell grid's nodes are not exactly mirror-symmetric (measured 0.27 %).
    close("no spin from a broadside impact (mirror symmetry)", abs(Iy * dw), 0.0, atol=1e-2 * a * m * dvz)

if case == "broadside":
    f = 4 * a * b / (c * d)

    def force(x):
        X = cs * x / d
        return f * kn * x * X / math.sqrt(1 + X * X)

    def energy(x):
        X = cs * x / d
        return f * kn * (d / cs) ** 2 * 0.5 * (X * math.sqrt(1 + X * X) - math.asinh(X))

    lo, hi = 0.0, 0.45 * d
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if energy(mid) < 0.5 * m * v * v else (lo, mid)
    dmax = 0.5 * (lo + hi)
    # contact time: m x'' = -F(x) from x = 0, x' = v until x returns to 0 (RK4)
    x, u, t, h = 0.0, v, 0.0, 1e-3 * dmax / v
    while True:
        def acc(y):
            return -force(max(y, 0.0)) / m
        k1x, k1u = u, acc(x)
        k2x, k2u = u + 0.5 * h * k1u, acc(x + 0.5 * h * k1x)
        k3x, k3u = u + 0.5 * h * k2u, acc(x + 0.5 * h * k2x)
        k4x, k4u = u + h * k3u, acc(x + h * k3x)
        xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u)
        if xn <= 0 and t > 0:
            t += h * x / (x - xn)
            break
        x, t = xn, t + h
    print(f"model: max overlap {dmax:.6g} m, peak force {force(dmax):.6g} N, contact time {t:.6g} s")
    # 10 %: the paraboloid limit and the 10-cell grid (the interpolant's zero level
    # lies inside the true surface by O(h^2 / R)).
    close("max overlap", s["max_overlap"], dmax, rtol=0.10)
    close("max normal force", s["max_normal_force"], force(dmax), rtol=0.10)
    close("contact duration", s["contact_duration"], t, rtol=0.10)
    close("normal restitution without spin", s["restitution_normal"], 1.0, atol=0.01)
finish()
