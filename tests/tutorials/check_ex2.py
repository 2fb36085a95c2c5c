"""ex2 single-particle impacts against analytic solutions.

Expected values are computed here from the formulas (docs/validation.md):
linear spring-dashpot (contact ends when the overlap returns to zero),
Hertz (Chung & Ooi 2011 tests 1-2), and rigid-body impulse theory for
oblique impacts in full sliding (Chung & Ooi test 4)."""
import math
import sys

from reeftest import summary, close, check, finish

exe, case = sys.argv[1], sys.argv[2]


def sphere_mass(R, rho):
    return 4.0 / 3.0 * math.pi * R**3 * rho


def hertz(R, rho, E, nu, v, wall):
    m = sphere_mass(R, rho)
    mstar = m if wall else m / 2
    Rstar = R if wall else R / 2
    Estar = 1.0 / (2 * (1 - nu * nu) / E)  # both bodies of the same material
    dmax = (15 * mstar * v * v / (16 * Estar * math.sqrt(Rstar))) ** 0.4
    fmax = 4.0 / 3.0 * Estar * math.sqrt(Rstar) * dmax**1.5
    tc = 2.94328 * dmax / v
    return dmax, fmax, tc


def linear(R, rho, kn, zeta, wall):
    m = sphere_mass(R, rho)
    mstar = m if wall else m / 2
    w0 = math.sqrt(kn / mstar)
    tc = math.pi / (w0 * math.sqrt(1 - zeta * zeta))
    e = math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta))
    return tc, e


if case.startswith("linear"):
    target = "wall" if case.endswith("wall") else "particle"
    R, rho, kn, zeta, v = 0.005, 2500.0, 1e5, 0.2, 0.5
    s = summary(exe, ["-impact_target", target, "-contact_type", "linear", "-contact_kn", kn, "-contact_damping_ratio", zeta,
                      "-contact_mu", 0, "-shape_sphere_radius", R, "-material_density", rho, "-impact_speed", v])
    tc, e = linear(R, rho, kn, zeta, target == "wall")
    close("contact duration", s["contact_duration"], tc, rtol=0.01)
    close("restitution", s["restitution_normal"], e, rtol=0.01)
elif case in ("hertz_particle", "hertz_wall"):
    wall = case == "hertz_wall"
    if wall:  # Chung & Ooi test 2: Al alloy sphere on a plane of the same material
        R, rho, E, nu, v = 0.10, 2700.0, 7.0e10, 0.33, 0.2
    else:  # Chung & Ooi test 1: two glass spheres, 20 m/s relative speed
        R, rho, E, nu, v = 0.010, 2800.0, 4.8e10, 0.20, 20.0
    s = summary(exe, ["-impact_target", "wall" if wall else "particle", "-contact_type", "hertz", "-contact_E", E, "-contact_nu", nu,
                      "-contact_mu", 0, "-shape_sphere_radius", R, "-material_density", rho, "-impact_speed", v])
    dmax, fmax, tc = hertz(R, rho, E, nu, v, wall)
    close("max overlap", s["max_overlap"], dmax, rtol=0.01)
    close("max force", s["max_normal_force"], fmax, rtol=0.01)
    close("contact duration", s["contact_duration"], tc, rtol=0.01)
    close("restitution (elastic)", s["restitution_normal"], 1.0, atol=1e-3)
    if not wall:
        close("Chung & Ooi test 1 max force (published 10.70 kN)", s["max_normal_force"], 10.70e3, rtol=0.01)
elif case.startswith("oblique"):
    # Chung & Ooi test 4 parameters: |v| = 3.9 m/s, mu = 0.092, e = 0.98.
    R, rho, kn, v, mu, e = 0.0025, 2500.0, 1e6, 3.9, 0.092, 0.98
    l = math.log(e)
    zeta = -l / math.sqrt(l * l + math.pi * math.pi)
    theta = 60.0 if case == "oblique_sliding" else 10.0
    s = summary(exe, ["-impact_target", "wall", "-contact_type", "linear", "-contact_kn", kn, "-contact_damping_ratio", zeta,
                      "-contact_mu", mu, "-shape_sphere_radius", R, "-material_density", rho, "-impact_speed", v, "-impact_angle", theta])
    th = math.radians(theta)
    close("normal restitution", s["restitution_normal"], e, rtol=0.01)
    wsl = 2.5 * mu * (1 + e) * v * math.cos(th) / R
    if case == "oblique_sliding":  # tan(theta) > 3.5 mu (1 + e): sliding throughout
        check("sliding regime", math.tan(th) > 3.5 * mu * (1 + e))
        close("tangential restitution", s["restitution_tangential"], 1 - mu * (1 + e) / math.tan(th), rtol=0.01)
        close("rebound angular velocity", s["rebound_angular_velocity"], wsl, rtol=0.01)
    else:  # below the threshold the contact sticks: less spin and less tangential loss than sliding would give
        check("sticking regime", math.tan(th) < 3.5 * mu * (1 + e))
        check("spin below the sliding value", s["rebound_angular_velocity"] < 0.99 * wsl, f"{s['rebound_angular_velocity']:.5g} < {wsl:.5g}")
        check("tangential restitution above the sliding value", s["restitution_tangential"] > 1 - mu * (1 + e) / math.tan(th),
              f"{s['restitution_tangential']:.5g}")
        check("spin from friction", s["rebound_angular_velocity"] > 0.1 * wsl)
elif case == "moving_wall":
    # An elastic sphere meeting a wall that moves towards it at u leaves at v + 2u
    # (a collision with an infinitely heavy body), for any contact law.
    R, rho, kn, v, u = 0.005, 2500.0, 1e5, 0.5, 0.2
    s = summary(exe, ["-impact_target", "wall", "-contact_type", "linear", "-contact_kn", kn, "-contact_mu", 0, "-shape_sphere_radius", R,
                      "-material_density", rho, "-impact_speed", v, "-wall_type", "plane", "-wall_plane_point", "0,0,0",
                      "-wall_plane_normal", "0,0,1", "-wall_plane_velocity", f"0,0,{u}"])
    close("rebound speed / impact speed", s["restitution_normal"], (v + 2 * u) / v, rtol=0.005)
else:
    raise SystemExit(f"unknown case {case}")
finish()
