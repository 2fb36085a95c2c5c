"""Chung & Ooi (2011) impact benchmarks 1-8 on ex2, against analytic results.

Usage: check_chung_ooi.py EX2 N   (N = 1..8, the paper's test number; "options" checks
the ex2 options these tests need).

Expected values come from chung_ooi.py: Hertz's closed form (tests 1-3), the
restitution the laws are given (test 3), rigid-body impulse theory with
Coulomb friction in gross sliding (tests 4-8: e.g. e_t = 1 - mu (1+e) cot(theta)
and R w' = 2.5 mu (1+e) v_n on a plane), and, between sticking and gross
sliding where tangential compliance reverses the contact slip (Maw, Barber &
Fawcett 1976, 1981) and rigid-body theory has no answer, the same contact
model (Hertz normal force, Mindlin's no-slip k_t = 8 G* a capped at mu max(F_n, 0))
integrated in chung_ooi.model_impact on a step 10 times finer than ex2's.
The plane is rigid (-wall_E 1e30): E* = E/(1-nu^2), G* = E/(2(2-nu)(1+nu)).

Tolerances: 2 % where a closed form exists (measured deviations are printed;
docs/validation.md lists them); 2 % of the friction-induced change where the
value crosses zero. Against the model integration: 1 % of the quantity's
gross-sliding change (mu (1+e) V_n m_n/m1 for velocities, 2.5 times that for
R w, mu (1+e) V_n m_n/m_t for the slip); the difference left is ex2's time
step (300-3000 steps a contact) resolving the onset of sliding.

In gross sliding with e = 0.5 (tests 6-8) ReefDEM's friction impulse exceeds
rigid-body theory's mu J_n by up to 3.35 % (the dashpot pulls at the end of the
contact and the cap is mu max(F_n, 0)): there the magnitude is held to the
model, the impulse-independent ratios to theory, and the excess is printed.

LS and SH spheres (-shape_ls_from sphere, -shape_sh_from sphere) meet the plane
and each other through node patches that become analytic sphere contacts, so
they are held to the same tolerances at a few points."""
import bisect
import math
import os
import sys
from concurrent.futures import ThreadPoolExecutor

from reeftest import run, close, check, finish
import chung_ooi as co
from chung_ooi import RIGID, shape, hertz, linear

exe, case = sys.argv[1], sys.argv[2]


def summaries(arglists):
    return co.summaries(exe, arglists)


def spin(s):
    return s["angular_velocity"][1]


def check_hertz_normal(label, s, mstar, Rstar, Estar, v):
    dmax, fmax, tc = co.hertz_normal(mstar, Rstar, Estar, v)
    close(f"{label}: max overlap", s["max_overlap"], dmax, rtol=0.02)
    close(f"{label}: max normal force", s["max_normal_force"], fmax, rtol=0.02)
    close(f"{label}: contact duration", s["contact_duration"], tc, rtol=0.02)
    close(f"{label}: restitution (elastic)", s["restitution_normal"], 1.0, rtol=0.02)
    return fmax, tc


def check_force_time(label, csv_path, mstar, Rstar, Estar, v):
    """The force history against Hertz's, integrated from m* d'' = -4/3 E* sqrt(R*) d^1.5."""
    rows, t0 = co.read_series(csv_path, v)
    ref = co.hertz_history(mstar, Rstar, Estar, v)
    ts, fs = [r[0] for r in ref["series"]], [r[2] for r in ref["series"]]
    worst = 0.0
    for t, _, f, _ in rows:
        k = bisect.bisect_left(ts, t - t0)
        fr = 0.0 if k in (0, len(ts)) else fs[k - 1] + (fs[k] - fs[k - 1]) * (t - t0 - ts[k - 1]) / (ts[k] - ts[k - 1])
        worst = max(worst, abs(f - fr))
    close(f"{label}: force history, largest |F(t) - F_Hertz(t)| / F_max", worst / ref["max_force"], 0.0, atol=0.02)


def sphere_pair(mat, R):
    E, nu, rho = co.MATERIALS[mat]
    m = co.sphere_mass(R, rho)
    return m, co.moduli(E, nu)


def check_oblique(label, s, a, b, mat, law, mu, e, kn=0.0):
    """An oblique impact of sphere a on b (a Body; INF mass: the rigid plane) against
    rigid-body theory in gross sliding and the model integration everywhere.

    The tangential impulse J of gross sliding is mu J_n in rigid-body theory. It changes the
    impactor's velocity by J/m1, its spin by R1 J/I1 (R1 dw = -2.5 dv) and the contact slip by
    J/m_t; the two ratios hold for any friction impulse and are checked against theory. The
    magnitude is checked against mu J_n where the law's normal force stays compressive. With a
    dashpot that pulls at the end of the contact (e = 0.5 here) the cap mu max(F_n, 0) lets the
    friction impulse exceed mu J_n, up to mu times the compressive part of J_n: the model
    integration has the same cap and is the reference; the excess is printed (docs/validation.md)."""
    ref = co.reference(a, b, mat, law, mu, e, kn)
    rig = co.rigid_impact(a, b, e, mu)
    Vn = b.vz - a.vz
    mn = 1.0 / (a.inv_m() + b.inv_m())
    J = mu * (1 + e) * Vn * mn  # rigid-body sliding impulse: the scale of every tangential change
    mt = 1.0 / (a.inv_m() + b.inv_m() + a.inv_rot() + b.inv_rot())
    dv, dw, dc = s["velocity"][0] - a.vx, spin(s) - a.wy, s["contact_tangential_velocity_after"] - co.slip(a, b)
    close(f"{label}: normal restitution", s["restitution_normal"], e, rtol=0.02)
    close(f"{label}: v_x' = model's (1 % of the sliding change mu(1+e) V_n m_n/m1)", s["velocity"][0], ref["vx"], atol=0.01 * J / a.m)
    close(f"{label}: R1 w' = model's (1 % of 2.5 mu(1+e) V_n m_n/m1)", spin(s) * a.R, ref["wy"] * a.R, atol=0.025 * J / a.m)
    close(f"{label}: contact slip after = model's (1 % of mu(1+e) V_n m_n/m_t)", s["contact_tangential_velocity_after"], ref["slip_after"], atol=0.01 * J / mt)
    if b.m != co.INF:
        close(f"{label}: target's v_x' = model's", s["target_velocity"][0], ref["target_vx"], atol=0.01 * J / b.m)
        close(f"{label}: target's R2 w' = model's", s["target_angular_velocity"][1] * b.R, ref["target_wy"] * b.R, atol=0.025 * J / b.m)
    if not rig["sliding"]:
        return rig, ref
    close(f"{label}: sliding, -R1 dw / dv = m1 R1^2/I1 = 2.5", -a.R * dw / dv, 2.5, rtol=0.02)
    close(f"{label}: sliding, dV_ct / dv = m1/m_t", dc / dv, a.m / mt, rtol=0.02)
    excess = ref["Jn_compressive"] / ref["Jn"] - 1
    got = abs(dv) * a.m / J - 1
    if excess < 0.005:
        close(f"{label}: sliding, v_x' = v_x - mu(1+e) V_n m_n/m1", s["velocity"][0], rig["vx"], atol=0.02 * J / a.m)
        close(f"{label}: sliding, w' = w + 2.5 mu(1+e) V_n m_n/(m1 R1)", spin(s), rig["wy"], atol=0.05 * J / (a.m * a.R))
        close(f"{label}: sliding, V_ct' = V_ct - mu(1+e) V_n m_n/m_t", s["contact_tangential_velocity_after"], rig["slip_after"], atol=0.02 * J / mt)
    else:
        print(f"     {label}: friction impulse {100 * got:+.2f} % over rigid-body theory's mu J_n (the model's cap allows up to "
              f"{100 * excess:+.2f} %, the dashpot's tensile share of J_n)")
    return rig, ref


if case == "1":
    # Two identical spheres, R = 10 mm, 10 m/s each (20 m/s relative); glass and limestone.
    R, v = 0.010, 20.0
    jobs = [(mat, kind) for mat in ("glass", "limestone") for kind in ("sphere", "ls", "sh")]
    tmp = os.environ.get("TMPDIR", "/tmp")
    csv = os.path.join(tmp, f"chung_ooi_1_{os.getpid()}.csv")
    out = summaries([shape(kind, R) + hertz(mat) + ["-impact_target", "particle", "-impact_speed", v]
                     + (["-impact_csv", csv] if (mat, kind) == ("glass", "sphere") else []) for mat, kind in jobs])
    for (mat, kind), s in zip(jobs, out):
        m, (Es, _) = sphere_pair(mat, R)
        check_hertz_normal(f"test 1 {mat} {kind}", s, m / 2, R / 2, Es, v)
        close(f"test 1 {mat} {kind}: the impactor stops", s["velocity"][2], 0.0, atol=0.02 * v)
        close(f"test 1 {mat} {kind}: the target leaves at the impact speed", s["target_velocity"][2], -v, rtol=0.02)
    m, (Es, _) = sphere_pair("glass", R)
    close("test 1 glass: published F_max 10.70 kN", out[0]["max_normal_force"], 10.70e3, rtol=0.02)
    check_force_time("test 1 glass sphere", csv, m / 2, R / 2, Es, v)
    os.remove(csv)
elif case == "2":
    # A sphere on a rigid plane, R = 0.1 m, 0.2 m/s; Al alloy and Mg alloy.
    R, v = 0.10, 0.2
    jobs = [(mat, kind) for mat in ("al_alloy", "mg_alloy") for kind in ("sphere", "ls", "sh")]
    csv = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"chung_ooi_2_{os.getpid()}.csv")
    out = summaries([shape(kind, R) + hertz(mat) + RIGID + ["-impact_target", "wall", "-impact_speed", v]
                     + (["-impact_csv", csv] if (mat, kind) == ("al_alloy", "sphere") else []) for mat, kind in jobs])
    for (mat, kind), s in zip(jobs, out):
        E, nu, rho = co.MATERIALS[mat]
        check_hertz_normal(f"test 2 {mat} {kind}", s, co.sphere_mass(R, rho), R, co.moduli(E, nu, co.INF)[0], v)
    close("test 2 Al alloy: published t_c 726 us", out[0]["contact_duration"], 726e-6, rtol=0.02)
    E, nu, rho = co.MATERIALS["al_alloy"]
    check_force_time("test 2 Al alloy sphere", csv, co.sphere_mass(R, rho), R, co.moduli(E, nu, co.INF)[0], v)
    os.remove(csv)
elif case == "3":
    # A sphere on a rigid plane, R = 2.5 mm, 3.9 m/s, with restitution e: e out = e in.
    # e = 0 (a perfectly plastic impact) is outside both laws: the hertz law takes e in (0, 1],
    # the linear one zeta < 1.
    R, v = 0.0025, 3.9
    kn = 2e7  # of the order of the Hertz secant stiffness here; the linear law's e does not depend on it
    jobs = [("hertz", "al_oxide", "sphere", e) for e in (0.2, 0.4, 0.6, 0.8, 1.0)]
    jobs += [("hertz", "cast_iron", "sphere", e) for e in (0.2, 0.6)]
    jobs += [("linear", "al_oxide", "sphere", e) for e in (0.2, 0.6)]
    jobs += [("hertz", "al_oxide", kind, 0.5) for kind in ("ls", "sh")]
    out = summaries([shape(kind, R) + (hertz(mat, e=e) if law == "hertz" else linear(mat, kn, e=e)) + RIGID
                     + ["-impact_target", "wall", "-impact_speed", v] for law, mat, kind, e in jobs])
    for (law, mat, kind, e), s in zip(jobs, out):
        close(f"test 3 {law} {mat} {kind}: restitution out = in ({e})", s["restitution_normal"], e, rtol=0.02)
elif case == "4":
    # Oblique impact on a rigid plane at |v| = 3.9 m/s, incident angle theta; mu = 0.092, e = 0.98.
    # Gross sliding for tan(theta) >= 3.5 mu (1+e) (theta >= 32.5 deg): e_t = 1 - mu(1+e) cot(theta),
    # R w' = 2.5 mu (1+e) v cos(theta), for any normal law. Below, the compliant contact's e_t dips
    # under the rolling value 5/7 (the contact slip reverses): checked against the model integration,
    # and its minimum must lie where the integration puts it.
    R, v, mu, e = 0.0025, 3.9, 0.092, 0.98
    th_c = math.degrees(math.atan(3.5 * mu * (1 + e)))
    m_ox = co.sphere_mass(R, co.MATERIALS["al_oxide"][2])

    def body(m, th):
        t = math.radians(th)
        return co.Body(m, R, vx=v * math.sin(t), vz=-v * math.cos(t))

    # the least e_t of the integrated model, on a 1-degree sweep
    sweep = [(th, co.reference(body(m_ox, th), co.Body(co.INF, 0), "al_oxide", "hertz", mu, e)["vx"] / body(m_ox, th).vx) for th in range(2, int(th_c) + 1)]
    th_min = min(sweep, key=lambda p: p[1])[0]
    print(f"model: e_t is least at theta = {th_min} deg (sliding from {th_c:.2f} deg)")
    micro = sorted({10, th_min, 30})
    jobs = [("hertz", "al_oxide", "sphere", th) for th in micro + [45, 70]]
    jobs += [("hertz", "al_alloy", "sphere", th) for th in (20, 60)]
    jobs += [("linear", "al_oxide", "sphere", th) for th in (45, 70)]
    jobs += [("hertz", "al_oxide", kind, th) for kind in ("ls", "sh") for th in (20, 60)]
    out = summaries([shape(kind, R) + (hertz(mat, mu, e) if law == "hertz" else linear(mat, 2e7, mu, e)) + RIGID
                     + ["-impact_target", "wall", "-impact_speed", v, "-impact_angle", th] for law, mat, kind, th in jobs])
    et = {}
    for (law, mat, kind, th), s in zip(jobs, out):
        t = math.radians(th)
        a = body(co.sphere_mass(R, co.MATERIALS[mat][2]), th)
        label = f"test 4 {law} {mat} {kind} theta {th}"
        rig, _ = check_oblique(label, s, a, co.Body(co.INF, 0), mat, law, mu, e, 2e7)
        check(f"{label}: sliding iff theta > {th_c:.2f}", rig["sliding"] == (th > th_c))
        if rig["sliding"]:
            close(f"{label}: e_t = 1 - mu(1+e) cot(theta)", s["restitution_tangential"], 1 - mu * (1 + e) / math.tan(t), rtol=0.02)
            close(f"{label}: w' = 2.5 mu (1+e) v_n / R", spin(s), 2.5 * mu * (1 + e) * v * math.cos(t) / R, rtol=0.02)
            close(f"{label}: rebound angle (centre)", s["rebound_angle"], math.degrees(math.atan2(rig["vx"], rig["vn_after"])), rtol=0.02)
            close(f"{label}: rebound angle (contact point)", s["rebound_contact_angle"], math.degrees(math.atan2(rig["slip_after"], rig["vn_after"])), rtol=0.02)
        if (law, mat, kind) == ("hertz", "al_oxide", "sphere"):
            et[th] = s["restitution_tangential"]
    lo = [th for th in micro if th != th_min]
    check(f"test 4: e_t is least at theta = {th_min} among {micro} (the model's minimum)", all(et[th_min] < et[th] for th in lo), str(et))
    check("test 4: e_t at the minimum below the rigid rolling value 5/7 (slip reversal)", et[th_min] < 5 / 7, f"({et[th_min]:.4f})")
elif case == "5":
    # Oblique impact on a rigid plane at v_n = 5 m/s, tangential v_t swept; R = 10 um, mu = 0.3, e = 1;
    # steel and polyethylene. Normalised: Psi = v_t/(mu v_n); gross sliding for Psi >= 3.5(1+e) = 7:
    # V_ct'/(mu v_n') = (Psi - 7)/e, R w'/(mu v_n) = 2.5(1+e) = 5. Below, the recoil V_ct' turns negative.
    # Polyethylene overlaps by 2.7 % of R here, so the lever arm R - d/2 takes about 1 % off the spin.
    R, vn, mu, e = 1e-5, 5.0, 0.3, 1.0
    jobs = [("hertz", mat, "sphere", psi) for mat in ("steel", "polyethylene") for psi in (0.5, 2.0, 4.0, 9.0, 12.0)]
    jobs += [("linear", "steel", "sphere", psi) for psi in (9.0, 12.0)]
    jobs += [("hertz", "steel", kind, psi) for kind in ("ls", "sh") for psi in (2.0, 12.0)]
    out = summaries([shape(kind, R) + (hertz(mat, mu) if law == "hertz" else linear(mat, 2e5, mu)) + RIGID
                     + ["-impact_target", "wall", "-impact_normal_velocity", vn, "-impact_tangential_velocity", psi * mu * vn]
                     for law, mat, kind, psi in jobs])
    for (law, mat, kind, psi), s in zip(jobs, out):
        a = co.Body(co.sphere_mass(R, co.MATERIALS[mat][2]), R, vx=psi * mu * vn, vz=-vn)
        label = f"test 5 {law} {mat} {kind} Psi {psi}"
        rig, _ = check_oblique(label, s, a, co.Body(co.INF, 0), mat, law, mu, e, 2e5)
        check(f"{label}: sliding iff Psi >= 3.5(1+e)", rig["sliding"] == (psi >= 3.5 * (1 + e)))
        recoil = s["contact_tangential_velocity_after"] / (mu * s["restitution_normal"] * vn)
        if rig["sliding"]:
            close(f"{label}: V_ct'/(mu v_n') = (Psi - 3.5(1+e))/e (within 2 % of 3.5(1+e))", recoil, (psi - 3.5 * (1 + e)) / e, atol=0.02 * 3.5 * (1 + e))
            close(f"{label}: R w'/(mu v_n) = 2.5(1+e)", spin(s) * R / (mu * vn), 2.5 * (1 + e), rtol=0.02)
        elif psi >= 1:
            check(f"{label}: the contact slip reverses (V_ct' < 0, tangential compliance)", recoil < 0, f"({recoil:.4f})")
        if psi == 2.0 and (law, kind) == ("hertz", "sphere"):
            # Mindlin's k_t = 8 G* a: the rebound slip here moves by about 1 % of mu(1+e) v_n per 1 % of k_t,
            # so it must lie nearer the model with 8 G* a than the models with k_t 3 % off either way.
            E, nu, _ = co.MATERIALS[mat]
            Es, Gs = co.moduli(E, nu, co.INF)
            got = s["contact_tangential_velocity_after"]
            off = {f: abs(got - co.model_impact(a, co.Body(co.INF, 0), "hertz", mu, 0.0, Es, f * Gs)["slip_after"]) for f in (0.97, 1.0, 1.03)}
            check(f"{label}: k_t = 8 G* a (nearer than k_t x 0.97, x 1.03)", off[1.0] < min(off[0.97], off[1.03]),
                  ", ".join(f"x{f}: {d:.3g} m/s" for f, d in off.items()))
elif case == "6":
    # A sphere with spin meets a rigid plane at v_n = 0.2 m/s, no tangential velocity of its centre;
    # R = 0.1 m, mu = 0.4, e = 0.5; Al alloy and nylon. The spin w = -V_ct/R sets the contact slip
    # V_ct = v_n tan(theta). q = 3.5 mu (1+e) v_n / V_ct <= 1: gross sliding, beta = -V_ct'/V_ct = q - 1,
    # v_x' = -mu(1+e) v_n, w' = w + 2.5 mu (1+e) v_n / R. Below, beta > 0: the slip reverses.
    R, vn, mu, e = 0.1, 0.2, 0.4, 0.5
    jobs = [("hertz", mat, "sphere", tn) for mat in ("al_alloy", "nylon") for tn in (0.5, 1.5, 3.0, 6.0)]
    jobs += [("linear", "al_alloy", "sphere", tn) for tn in (3.0, 6.0)]
    jobs += [("hertz", "al_alloy", kind, tn) for kind in ("ls", "sh") for tn in (1.5, 6.0)]
    out = summaries([shape(kind, R) + (hertz(mat, mu, e) if law == "hertz" else linear(mat, 1e7, mu, e)) + RIGID
                     + ["-impact_target", "wall", "-impact_normal_velocity", vn, "-impact_spin", -vn * tn / R]
                     for law, mat, kind, tn in jobs])
    for (law, mat, kind, tn), s in zip(jobs, out):
        a = co.Body(co.sphere_mass(R, co.MATERIALS[mat][2]), R, vz=-vn, wy=-vn * tn / R)
        label = f"test 6 {law} {mat} {kind} tan(theta) {tn}"
        close(f"{label}: incident slip v_n tan(theta)", s["contact_tangential_velocity_before"], vn * tn, rtol=1e-3)  # an LS sphere's equivalent radius is within 0.1 % of R
        rig, _ = check_oblique(label, s, a, co.Body(co.INF, 0), mat, law, mu, e, 1e7)
        q = 3.5 * mu * (1 + e) * vn / (vn * tn)
        check(f"{label}: sliding iff q = 3.5 mu(1+e) v_n/V_ct <= 1 (q = {q:.3f})", rig["sliding"] == (q <= 1))
        beta = -s["contact_tangential_velocity_after"] / (vn * tn)
        if not rig["sliding"]:
            check(f"{label}: the contact slip reverses (beta > 0, tangential compliance)", beta > 0, f"({beta:.4f})")
elif case in ("7", "8"):
    # 7: two identical spheres (R = 0.1 m; Al alloy and copper), 0.2 m/s each along the normal
    #    (0.4 m/s relative), spinning about y. Equal and opposite spins (w, -w) move the contact points
    #    together: no slip, so nothing changes but the normal velocity (w' = w, no tangential velocity).
    #    Equal spins (w, w) slip at 2 R w against each other: rigid-body theory for two spheres.
    # 8: a sphere of R = 0.1 m meets one of 0.5 m at rest (both Al alloy, or both nylon) at 0.2 m/s,
    #    with spin w = -V_ct/R; the target's finite mass and size enter m_n = m1 m2/(m1+m2) and
    #    1/m_t = 1/m1 + 1/m2 + R1^2/I1 + R2^2/I2: gross sliding when V_ct >= mu(1+e) V_n m_n/m_t.
    mu, e = 0.4, 0.5
    if case == "7":
        R1, R2, V, mats = 0.1, 0.1, 0.4, ("al_alloy", "copper")
        sweep = [("opposite", w) for w in (1.0, 10.0)] + [("equal", w) for w in (1.0, 3.0, 10.0, 20.0)]
    else:
        R1, R2, V, mats = 0.1, 0.5, 0.2, ("al_alloy", "nylon")
        sweep = [("impactor", tn) for tn in (0.5, 1.5, 4.0, 8.0)]
    jobs = [("hertz", mat, "sphere", sw) for mat in mats for sw in sweep if mat == mats[0] or sw[0] != "opposite"]
    jobs += [("linear", mats[0], "sphere", sw) for sw in sweep[-2:]]
    jobs += [("hertz", mats[0], kind, sw) for kind in ("ls", "sh") for sw in (sweep[1], sweep[-1])]

    def spins(sw):
        how, x = sw
        if how == "impactor":  # x = tan(theta): the impactor's spin alone makes the slip V tan(theta)
            return -V * x / R1, 0.0
        return x, -x if how == "opposite" else x

    def args(law, mat, kind, sw):
        w1, w2 = spins(sw)
        a = shape(kind, R1) + (shape(kind, R2, "target_") if R2 != R1 else [])
        a += hertz(mat, mu, e) if law == "hertz" else linear(mat, 1e7, mu, e)
        return a + ["-impact_target", "particle", "-impact_normal_velocity", V, "-impact_spin", w1, "-impact_target_spin", w2]

    out = summaries([args(*j) for j in jobs])
    for (law, mat, kind, sw), s in zip(jobs, out):
        w1, w2 = spins(sw)
        rho = co.MATERIALS[mat][2]
        a, b = co.Body(co.sphere_mass(R1, rho), R1, vz=-V, wy=w1), co.Body(co.sphere_mass(R2, rho), R2, wy=w2)
        label = f"test {case} {law} {mat} {kind} {sw[0]} {sw[1]}"
        close(f"{label}: incident slip", s["contact_tangential_velocity_before"], co.slip(a, b), rtol=1e-3, atol=1e-12)
        close(f"{label}: tangential momentum kept (0)", a.m * s["velocity"][0] + b.m * s["target_velocity"][0], 0.0, atol=1e-6 * a.m * V)
        if co.slip(a, b) == 0:
            close(f"{label}: normal restitution", s["restitution_normal"], e, rtol=0.02)
            close(f"{label}: no slip, the spin is kept", spin(s), w1, rtol=1e-6)
            close(f"{label}: no slip, the target's spin is kept", s["target_angular_velocity"][1], w2, rtol=1e-6)
            close(f"{label}: no tangential velocity", s["velocity"][0], 0.0, atol=1e-9 * V)
            continue
        check_oblique(label, s, a, b, mat, law, mu, e, 1e7)
elif case == "options":
    # The ex2 options these tests use refuse what they cannot mean, naming the option.
    cases = [("speed and components together", ["-impact_speed", 1, "-impact_normal_velocity", 1], "-impact_speed", "not both"),
             ("tangential without normal component", ["-impact_tangential_velocity", 1], "needs -impact_normal_velocity"),
             ("normal component not positive", ["-impact_normal_velocity", 0], "-impact_normal_velocity must be a positive"),
             ("target spin against a wall", ["-impact_target_spin", 1], "-impact_target_spin needs -impact_target particle"),
             ("target shape against a wall", ["-target_shape_type", "sphere"], "-target_shape_type needs -impact_target particle"),
             ("non-finite spin", ["-impact_spin", "inf"], "-impact_spin must be a finite")]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda c: run(exe, c[1], check=False), cases))
    for (name, _, *needles), (rc, out) in zip(cases, results):
        check(name, rc != 0 and all(n in out for n in needles), "" if rc != 0 else "(ran)")
else:
    raise SystemExit(f"unknown case {case}; valid: 1-8, options")
finish()
