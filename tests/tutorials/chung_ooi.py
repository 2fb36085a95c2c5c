"""The Chung & Ooi (2011) impact benchmarks: parameters, analytic results and a
reference integration of ReefDEM's contact model, shared by the ctest script
check_chung_ooi.py and scripts/plot_chung_ooi.py.

Geometry is ex2's: the contact normal is +z, the impactor comes down onto the
plane z = 0 or onto a target sphere below it and moves in the x-z plane;
spins are about y. The contact points' tangential velocities (along x) are
v_x - R w_y for the impactor and v_x + R2 w_y for the target; their
difference (impactor less target) is the slip V_ct.

Three levels of reference:
  hertz_normal        Hertz's closed form for delta_max, F_max, t_c;
  rigid_impact        impulse theory of rigid spheres with Coulomb friction:
                      gross sliding when |V_ct| >= mu (1 + e) V_n m_n / m_t
                      (3.5 mu (1 + e) V_n for a solid sphere on a plane), else
                      the contact points end rolling (V_ct' = 0);
  model_impact        the contact model ReefDEM implements (Hertz or linear
                      normal force with its dashpot; an incremental tangential
                      spring, Mindlin's k_t = 8 G* a for Hertz, capped at
                      mu max(F_n, 0)) integrated here on a step ten times
                      finer than ex2's default.
                      Between sticking and gross sliding the tangential
                      compliance makes the contact slip reverse (Maw, Barber &
                      Fawcett 1976, 1981); rigid-body theory has no answer
                      there and this integration is the reference.
"""
import math
from concurrent.futures import ThreadPoolExecutor

INF = float("inf")

# Materials of the paper's tests: (E Pa, nu, rho kg/m^3).
MATERIALS = {
    "glass": (4.8e10, 0.20, 2800.0),
    "limestone": (2.0e10, 0.25, 2500.0),
    "al_alloy": (7.0e10, 0.33, 2700.0),
    "mg_alloy": (4.5e10, 0.35, 1800.0),
    "al_oxide": (3.8e11, 0.23, 4000.0),
    "cast_iron": (1.0e11, 0.25, 7000.0),
    "steel": (2.08e11, 0.30, 7850.0),
    "polyethylene": (1.0e9, 0.40, 1400.0),
    "nylon": (2.5e9, 0.40, 1000.0),
    "copper": (1.2e11, 0.35, 8900.0),
}


def sphere_mass(R, rho):
    return 4.0 / 3.0 * math.pi * R**3 * rho


def moduli(E1, nu1, E2=None, nu2=None):
    """E* and G* of two bodies; E2 = INF is a rigid body, None the same material."""
    if E2 is None:
        E2, nu2 = E1, nu1
    ie = (1 - nu1 * nu1) / E1 + (0.0 if E2 == INF else (1 - nu2 * nu2) / E2)
    ig = 2 * (2 - nu1) * (1 + nu1) / E1 + (0.0 if E2 == INF else 2 * (2 - nu2) * (1 + nu2) / E2)
    return 1.0 / ie, 1.0 / ig


def hertz_normal(mstar, Rstar, Estar, v):
    """Elastic Hertz impact at approach speed v: (delta_max, F_max, t_c)."""
    dmax = (15 * mstar * v * v / (16 * Estar * math.sqrt(Rstar))) ** 0.4
    fmax = 4.0 / 3.0 * Estar * math.sqrt(Rstar) * dmax**1.5
    return dmax, fmax, 2.94328 * dmax / v  # 2 sqrt(pi) Gamma(2/5) / (2.5 Gamma(9/10)) = 2.94328 (Johnson 1985)


def linear_zeta(e):
    """Damping ratio of a linear spring-dashpot with restitution e (contact ends at zero overlap)."""
    le = math.log(e)
    return -le / math.sqrt(le * le + math.pi * math.pi)


def hertz_zeta(e):
    """The hertz law's damping ratio for -contact_restitution e (LIGGGHTS' mapping)."""
    return math.sqrt(5.0 / 6.0) * linear_zeta(e)


class Body:
    """A solid sphere (I = 2/5 m R^2) with velocity (vx, vz) and spin wy; m = INF: a rigid plane."""

    def __init__(self, m, R, vx=0.0, vz=0.0, wy=0.0):
        self.m, self.R, self.vx, self.vz, self.wy = m, R, vx, vz, wy
        self.I = 0.4 * m * R * R if m != INF else INF

    def inv_m(self):
        return 0.0 if self.m == INF else 1.0 / self.m

    def inv_rot(self):  # R^2 / I
        return 0.0 if self.m == INF else self.R * self.R / self.I


def _finals(a, b, Jn, Jx):
    """Velocities after impulses Jn (along +z on a) and Jx (along +x on a; -Jx on b)."""
    out = {"vz": a.vz + Jn * a.inv_m(), "vx": a.vx + Jx * a.inv_m(), "wy": a.wy - (a.R * Jx / a.I if a.m != INF else 0.0)}
    out["target_vz"] = b.vz - Jn * b.inv_m()
    out["target_vx"] = b.vx - Jx * b.inv_m()
    out["target_wy"] = b.wy - (b.R * Jx / b.I if b.m != INF else 0.0)
    vn1 = out["vz"] - out["target_vz"]
    vt1 = out["vx"] - out["target_vx"]
    out["slip_after"] = vt1 - a.R * out["wy"] - (b.R * out["target_wy"] if b.m != INF else 0.0)
    out["vn_after"] = vn1
    return out


def slip(a, b):
    return (a.vx - a.R * a.wy) - (b.vx + (b.R * b.wy if b.m != INF else 0.0))


def rigid_impact(a, b, e, mu):
    """Impulse theory of rigid spheres: returns _finals plus 'sliding' (gross sliding throughout)."""
    mn = 1.0 / (a.inv_m() + b.inv_m())
    mt = 1.0 / (a.inv_m() + b.inv_m() + a.inv_rot() + b.inv_rot())
    Vn = b.vz - a.vz  # approach speed (a comes down)
    Jn = mn * (1 + e) * Vn
    V = slip(a, b)
    Jstick = mt * V  # the impulse that brings the slip to zero
    sliding = abs(Jstick) >= mu * Jn
    Jt = mu * Jn * math.copysign(1.0, V) if sliding else Jstick
    out = _finals(a, b, Jn, -Jt)
    out["sliding"] = sliding
    return out


def model_impact(a, b, law, mu, zeta, Estar=0.0, Gstar=0.0, kn=0.0, kt=0.0, steps=5000, series=False):
    """ReefDEM's contact model for two spheres (or a sphere and a plane) aligned on z.

    law 'hertz': F_n = 4/3 E* a d + 2 zeta sqrt(k m*) d', a = sqrt(R* d), k = 2 E* a, k_t = 8 G* a;
    law 'linear': F_n = kn d + 2 zeta sqrt(kn m*) d', k_t = kt (d' the approach rate; F_n is not
    clipped, so a dashpot may pull at the end of the contact). The tangential force T on the
    impactor follows T' = -k_t V_ct, capped at mu max(F_n, 0) (the cap keeps the spring's sign);
    no tangential dashpot. It acts at the middle of the overlap, R_i - d/2 from each centre, as in
    ReefDEM. The normal stays along z (the centres' tangential drift during the contact is
    neglected). Velocity Verlet on about `steps` steps per contact; returns _finals-like velocities,
    'duration', 'max_overlap', 'max_force', the normal impulse 'Jn' and its compressive part
    'Jn_compressive', and, if asked, 'series' [(t, d, F_n, T)]."""
    mn = 1.0 / (a.inv_m() + b.inv_m())
    Rs = a.R * b.R / (a.R + b.R) if b.m != INF else a.R
    Vn = b.vz - a.vz
    tc = hertz_normal(mn, Rs, Estar, Vn)[2] if law == "hertz" else math.pi * math.sqrt(mn / kn)
    h = tc / steps
    ia, ib = a.inv_m(), b.inv_m()
    ra = 1.0 / a.I if a.m != INF else 0.0
    rb = 1.0 / b.I if b.m != INF else 0.0

    def forces(d, dd):  # normal force and tangential stiffness at overlap d, approach rate dd
        if law == "hertz":
            ar = math.sqrt(Rs * d)
            return 4.0 / 3.0 * Estar * ar * d + 2 * zeta * math.sqrt(2 * Estar * ar * mn) * dd, 8 * Gstar * ar
        return kn * d + 2 * zeta * math.sqrt(kn * mn) * dd, kt

    d, u, T, t = 0.0, Vn, 0.0, 0.0  # overlap, approach rate, tangential force on a
    v1, w1, v2, w2 = a.vx, a.wy, b.vx, b.wy
    fn = Jn = Jc = dmax = fmax = 0.0
    out_series = []

    def kick(T, d):  # half a step of the tangential force T acting at the middle of the overlap
        la, lb = a.R - 0.5 * d, b.R - 0.5 * d
        return (v1 + 0.5 * h * T * ia, w1 - 0.5 * h * la * T * ra, v2 - 0.5 * h * T * ib, w2 - 0.5 * h * lb * T * rb)

    while True:
        u_half = u - 0.5 * h * fn / mn
        Jn, Jc = Jn + 0.5 * h * fn, Jc + 0.5 * h * max(fn, 0.0)
        v1, w1, v2, w2 = kick(T, d)
        d += h * u_half
        t += h
        if d <= 0:
            break
        fn, ktan = forces(d, u_half)
        vslip = (v1 - (a.R - 0.5 * d) * w1) - (v2 + ((b.R - 0.5 * d) * w2 if b.m != INF else 0.0))
        T -= ktan * vslip * h
        cap = mu * max(fn, 0.0)
        if abs(T) > cap:
            T = math.copysign(cap, T)
        u = u_half - 0.5 * h * fn / mn
        Jn, Jc = Jn + 0.5 * h * fn, Jc + 0.5 * h * max(fn, 0.0)
        v1, w1, v2, w2 = kick(T, d)
        dmax, fmax = max(dmax, d), max(fmax, fn)
        if series:
            out_series.append((t, d, fn, T))
    out = {"vz": a.vz + Jn * ia, "vx": v1, "wy": w1, "target_vz": b.vz - Jn * ib, "target_vx": v2, "target_wy": w2}
    out["vn_after"] = out["vz"] - out["target_vz"]
    out["slip_after"] = (v1 - a.R * w1) - (v2 + (b.R * w2 if b.m != INF else 0.0))
    out.update(duration=t - h + (d - h * u_half) / -u_half, max_overlap=dmax, max_force=fmax, Jn=Jn, Jn_compressive=Jc, series=out_series)
    return out


def hertz_history(mstar, Rstar, Estar, v):
    """The elastic Hertz impact at approach speed v, its force history in 'series'."""
    return model_impact(Body(mstar, Rstar, vz=-v), Body(INF, 0), "hertz", 0.0, 0.0, Estar, 1.0, series=True)


def read_series(path, v):
    """Rows (time, overlap, F_n, F_t) of ex2's -impact_csv, and the contact start (the first
    overlap traced back at the approach speed v)."""
    rows = [list(map(float, line.split(","))) for line in open(path).read().split("\n")[1:] if line]
    return rows, rows[0][0] - rows[0][1] / v


def reference(a, b, mat, law, mu, e, kn=0.0):
    """model_impact for material mat (b of INF mass: the rigid plane) under the hertz law with
    -contact_restitution e, or the linear law with k_n = kn, k_t = 2/7 k_n (ReefDEM's default)."""
    E, nu, _ = MATERIALS[mat]
    Es, Gs = moduli(E, nu, INF) if b.m == INF else moduli(E, nu)
    if law == "hertz":
        return model_impact(a, b, "hertz", mu, hertz_zeta(e) if e < 1 else 0.0, Es, Gs)
    return model_impact(a, b, "linear", mu, linear_zeta(e) if e < 1 else 0.0, kn=kn, kt=2.0 / 7.0 * kn)


# ex2 options of the benchmarks.
RIGID = ["-wall_E", 1e30, "-wall_nu", 0.3]  # the paper's rigid plane


def shape(kind, R, prefix=""):
    """ex2 options of a sphere of radius R as an analytic sphere, a level set or spherical harmonics."""
    p = "-" + prefix
    if kind == "sphere":
        return [p + "shape_type", "sphere", p + "shape_sphere_radius", R]
    if kind == "ls":
        return [p + "shape_type", "ls", p + "shape_ls_from", "sphere", p + "shape_ls_radius", R, p + "shape_ls_nodes", 500]
    return [p + "shape_type", "sh", p + "shape_sh_from", "sphere", p + "shape_sh_radius", R, p + "shape_sh_nodes", 500]


def hertz(mat, mu=0.0, e=None):
    E, nu, rho = MATERIALS[mat]
    a = ["-contact_type", "hertz", "-contact_E", E, "-contact_nu", nu, "-contact_mu", mu, "-material_density", rho]
    return a + (["-contact_restitution", e] if e is not None else [])


def linear(mat, kn, mu=0.0, e=1.0):
    """Linear spring-dashpot with restitution e and the default k_t = 2/7 k_n."""
    return ["-contact_type", "linear", "-contact_kn", kn, "-contact_damping_ratio", linear_zeta(e) if e < 1 else 0,
            "-contact_mu", mu, "-material_density", MATERIALS[mat][2]]


def summaries(exe, arglists, workers=4):
    """Runs ex2 once per argument list, a few at a time (a run mostly waits on MPI start-up)."""
    from reeftest import summary
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda a: summary(exe, a), arglists))
