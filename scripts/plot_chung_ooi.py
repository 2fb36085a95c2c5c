#!/usr/bin/python3
"""Figures of the Chung & Ooi (2011) impact benchmarks from ex2 sweeps.

Usage: scripts/plot_chung_ooi.py EX2 [OUTDIR]   (default OUTDIR: docs/figures)

Writes chung_ooi_1_2_force.png (force against time, tests 1-2), chung_ooi_3.png
(restitution out against in), chung_ooi_4.png ... chung_ooi_8.png (the oblique
sweeps). Points: ex2 with analytic spheres under the hertz law (open symbols:
linear law). Dashed: rigid-body impulse theory (Hertz for tests 1-2). Solid:
ReefDEM's contact model integrated on a finer step (tests/tutorials/chung_ooi.py),
the reference between sticking and gross sliding. Quantities and signs are ex2's:
normal +z, motion in x-z, spin about +y, contact slip V_ct = v_x - R w_y."""
import math
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "tutorials"))
import chung_ooi as co  # noqa: E402
from chung_ooi import RIGID, shape, hertz, linear  # noqa: E402

exe = sys.argv[1]
outdir = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "figures")
WALL = co.Body(co.INF, 0)
COLORS = ["tab:blue", "tab:red"]


def runs(arglists):
    return co.summaries(exe, arglists)


def dress(ax, xlabel, ylabel, legend=False):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8)


def save(fig, name):
    fig.tight_layout()
    path = os.path.join(outdir, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)


def force_time():
    """Tests 1 and 2: the contact force against time, ex2 against Hertz."""
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
    with tempfile.TemporaryDirectory() as tmp:
        cases = [(0, "glass", 0.010, 20.0, "particle"), (0, "limestone", 0.010, 20.0, "particle"),
                 (1, "al_alloy", 0.10, 0.2, "wall"), (1, "mg_alloy", 0.10, 0.2, "wall")]
        csvs = [os.path.join(tmp, f"{i}.csv") for i in range(len(cases))]
        runs([shape("sphere", R) + hertz(mat) + (RIGID if tgt == "wall" else []) + ["-impact_target", tgt, "-impact_speed", v, "-impact_csv", c]
              for (_, mat, R, v, tgt), c in zip(cases, csvs)])
        for k, ((ax_i, mat, R, v, tgt), c) in enumerate(zip(cases, csvs)):
            E, nu, rho = co.MATERIALS[mat]
            m = co.sphere_mass(R, rho)
            mstar, Rstar = (m / 2, R / 2) if tgt == "particle" else (m, R)
            Es = co.moduli(E, nu)[0] if tgt == "particle" else co.moduli(E, nu, co.INF)[0]
            rows, t0 = co.read_series(c, v)
            ref = co.hertz_history(mstar, Rstar, Es, v)
            ax = axs[ax_i]
            col = COLORS[k % 2]
            ax.plot([r[0] * 1e6 for r in ref["series"]], [r[2] / 1e3 for r in ref["series"]], "--", color=col, lw=1.2, label=f"{mat}: Hertz")
            step = max(1, len(rows) // 25)
            ax.plot([(r[0] - t0) * 1e6 for r in rows[::step]], [r[2] / 1e3 for r in rows[::step]], "o", color=col, ms=4, mfc="none", label=f"{mat}: ReefDEM")
    axs[0].set_title("test 1: two identical spheres, R = 10 mm, 20 m/s")
    axs[1].set_title("test 2: sphere on a rigid plane, R = 0.1 m, 0.2 m/s")
    for ax in axs:
        dress(ax, "time (µs)", "normal contact force (kN)", legend=True)
    save(fig, "chung_ooi_1_2_force.png")


def restitution():
    """Test 3: restitution out against in on a rigid plane."""
    R, v = 0.0025, 3.9
    es = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    sets = [("hertz", "al_oxide", "o"), ("hertz", "cast_iron", "s"), ("linear", "al_oxide", "^")]
    out = runs([shape("sphere", R) + (hertz(mat, e=e) if law == "hertz" else linear(mat, 2e7, e=e)) + RIGID + ["-impact_target", "wall", "-impact_speed", v]
                for law, mat, _ in sets for e in es])
    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot([0, 1], [0, 1], "k--", lw=1, label="e out = e in")
    for k, (law, mat, mk) in enumerate(sets):
        ax.plot(es, [s["restitution_normal"] for s in out[k * len(es):(k + 1) * len(es)]], mk, mfc="none", ms=6, label=f"{law}, {mat}")
    ax.set_title("test 3: R = 2.5 mm, 3.9 m/s on a rigid plane")
    dress(ax, "restitution coefficient given", "restitution coefficient of the rebound", legend=True)
    save(fig, "chung_ooi_3.png")


def oblique_plane_4():
    """Test 4: |v| = 3.9 m/s at incident angle theta; mu = 0.092, e = 0.98."""
    R, v, mu, e = 0.0025, 3.9, 0.092, 0.98
    th_sim = list(range(5, 90, 5))
    th_fine = [x * 0.5 for x in range(2, 178)]
    mats = ["al_oxide", "al_alloy"]
    out = runs([shape("sphere", R) + hertz(mat, mu, e) + RIGID + ["-impact_target", "wall", "-impact_speed", v, "-impact_angle", th] for mat in mats for th in th_sim])
    lin = runs([shape("sphere", R) + linear("al_oxide", 2e7, mu, e) + RIGID + ["-impact_target", "wall", "-impact_speed", v, "-impact_angle", th] for th in th_sim])
    fig, axs = plt.subplots(1, 3, figsize=(14, 4.2))

    def body(mat, th):
        t = math.radians(th)
        return co.Body(co.sphere_mass(R, co.MATERIALS[mat][2]), R, vx=v * math.sin(t), vz=-v * math.cos(t))

    def quantities(s, a):  # e_t, w', rebound angle of the contact point
        return s["restitution_tangential"], s["angular_velocity"][1], s["rebound_contact_angle"]

    def from_model(r, a):
        return r["vx"] / a.vx, r["wy"], math.degrees(math.atan2(r["slip_after"], r["vn_after"]))

    for k, mat in enumerate(mats):
        rig = [from_model(co.rigid_impact(body(mat, th), WALL, e, mu), body(mat, th)) for th in th_fine]
        mod = [from_model(co.reference(body(mat, th), WALL, mat, "hertz", mu, e), body(mat, th)) for th in th_fine]
        sim = [quantities(s, None) for s in out[k * len(th_sim):(k + 1) * len(th_sim)]]
        for q in range(3):
            axs[q].plot(th_fine, [r[q] for r in rig], "--", color=COLORS[k], lw=1)
            axs[q].plot(th_fine, [r[q] for r in mod], "-", color=COLORS[k], lw=1, label=f"{mat}: model")
            axs[q].plot(th_sim, [r[q] for r in sim], "o", color=COLORS[k], ms=5, label=f"{mat}: ReefDEM hertz")
    for q in range(3):
        axs[q].plot(th_sim, [quantities(s, None)[q] for s in lin], "^", color="k", mfc="none", ms=6, label="al_oxide: ReefDEM linear")
        axs[q].axvline(math.degrees(math.atan(3.5 * mu * (1 + e))), color="gray", lw=0.8, ls=":")
    for ax, y in zip(axs, ("tangential restitution e_t = v_t'/v_t", "rebound angular velocity ω'_y (rad/s)", "rebound angle of the contact point (degrees)")):
        dress(ax, "incident angle θ (degrees)", y)
    axs[0].legend(fontsize=7)
    fig.suptitle("test 4: |v| = 3.9 m/s on a rigid plane, μ = 0.092, e = 0.98 (dashed: rigid-body theory; dotted: onset of gross sliding)", fontsize=10)
    save(fig, "chung_ooi_4.png")


def oblique_plane_5():
    """Test 5: v_n = 5 m/s, v_t swept; R = 10 um, mu = 0.3, e = 1."""
    R, vn, mu, e = 1e-5, 5.0, 0.3, 1.0
    psi_sim = [0.25, 0.5, 1, 1.5, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14]
    psi_fine = [x * 0.1 for x in range(1, 141)]
    mats = ["steel", "polyethylene"]
    out = runs([shape("sphere", R) + hertz(mat, mu) + RIGID + ["-impact_target", "wall", "-impact_normal_velocity", vn, "-impact_tangential_velocity", p * mu * vn]
                for mat in mats for p in psi_sim])
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))

    def norm(slip, vn1, wy):
        return slip / (mu * vn1), wy * R / (mu * vn)

    for k, mat in enumerate(mats):
        m = co.sphere_mass(R, co.MATERIALS[mat][2])
        for how, style in (("rigid", "--"), ("model", "-")):
            ys = []
            for p in psi_fine:
                a = co.Body(m, R, vx=p * mu * vn, vz=-vn)
                r = co.rigid_impact(a, WALL, e, mu) if how == "rigid" else co.reference(a, WALL, mat, "hertz", mu, e)
                ys.append(norm(r["slip_after"], r["vn_after"], r["wy"]))
            for q in range(2):
                axs[q].plot(psi_fine, [y[q] for y in ys], style, color=COLORS[k], lw=1, label=f"{mat}: {how}" if how == "model" else None)
        sim = [norm(s["contact_tangential_velocity_after"], s["restitution_normal"] * vn, s["angular_velocity"][1]) for s in out[k * len(psi_sim):(k + 1) * len(psi_sim)]]
        for q in range(2):
            axs[q].plot(psi_sim, [y[q] for y in sim], "o", color=COLORS[k], ms=5, label=f"{mat}: ReefDEM")
    for ax, y in zip(axs, ("normalised recoil V_ct' / (μ v_n')", "normalised spin R ω'_y / (μ v_n)")):
        ax.axvline(3.5 * (1 + e), color="gray", lw=0.8, ls=":")
        dress(ax, "normalised incident slip v_t / (μ v_n)", y)
    axs[0].legend(fontsize=8)
    fig.suptitle("test 5: v_n = 5 m/s, R = 10 µm, μ = 0.3, e = 1 (dashed: rigid-body theory)", fontsize=10)
    save(fig, "chung_ooi_5.png")


def spin_sweep(test, R1, R2, V, mats, mu, e, tans, target):
    """Tests 6 and 8: a spinning sphere (slip V tan(theta), no centre tangential velocity) meets a
    rigid plane or a resting sphere of radius R2. beta = -V_ct'/V_ct against q = 3.5 mu (1+e) V / V_ct
    (the paper's axes) and the tangent of the recoil against that of the incidence."""
    fine = [x * 0.05 for x in range(2, 161)]
    extra = shape("sphere", R2, "target_") if target and R2 != R1 else []
    tgt = ["-impact_target", "particle"] if target else ["-impact_target", "wall"] + RIGID
    out = runs([shape("sphere", R1) + extra + hertz(mat, mu, e) + tgt + ["-impact_normal_velocity", V, "-impact_spin", -V * t / R1] for mat in mats for t in tans])
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))

    def bodies(mat, t):
        rho = co.MATERIALS[mat][2]
        a = co.Body(co.sphere_mass(R1, rho), R1, vz=-V, wy=-V * t / R1)
        return a, (co.Body(co.sphere_mass(R2, rho), R2) if target else WALL)

    for k, mat in enumerate(mats):
        for how, style in (("rigid", "--"), ("model", "-")):
            xs, b1, rec = [], [], []
            for t in fine:
                a, b = bodies(mat, t)
                r = co.rigid_impact(a, b, e, mu) if how == "rigid" else co.reference(a, b, mat, "hertz", mu, e)
                xs.append(3.5 * mu * (1 + e) / t)
                b1.append(-r["slip_after"] / (V * t))
                rec.append(r["slip_after"] / r["vn_after"])
            axs[0].plot(xs, b1, style, color=COLORS[k], lw=1, label=f"{mat}: model" if how == "model" else None)
            axs[1].plot(fine, rec, style, color=COLORS[k], lw=1)
        sims = out[k * len(tans):(k + 1) * len(tans)]
        axs[0].plot([3.5 * mu * (1 + e) / t for t in tans], [-s["contact_tangential_velocity_after"] / (V * t) for s, t in zip(sims, tans)], "o", color=COLORS[k], ms=5,
                    label=f"{mat}: ReefDEM")
        axs[1].plot(tans, [s["contact_tangential_velocity_after"] / (s["restitution_normal"] * V) for s in sims], "o", color=COLORS[k], ms=5)
    axs[0].set_xlim(0, 12)
    dress(axs[0], "q = 3.5 μ (1+e) V_n / V_ct", "β = -V_ct' / V_ct", legend=True)
    dress(axs[1], "tangent of the incident angle V_ct / V_n", "tangent of the recoil angle V_ct' / V_n'")
    where = f"a resting sphere of R = {R2} m" if target else "a rigid plane"
    fig.suptitle(f"test {test}: sphere of R = {R1} m with spin meets {where} at {V} m/s, μ = {mu}, e = {e} (dashed: rigid-body theory)", fontsize=10)
    save(fig, f"chung_ooi_{test}.png")


def two_spheres_7():
    """Test 7: two identical spheres, 0.2 m/s each; spins (w, -w): no slip; (w, w): slip 2 R w."""
    R, V, mu, e = 0.1, 0.4, 0.4, 0.5
    ws = [0.5, 1, 2, 3, 4, 5, 6, 8, 10, 15, 20, 25]
    fine = [x * 0.1 for x in range(1, 251)]
    mats = ["al_alloy", "copper"]
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))
    for sense, sign, mk in (("equal", 1, "o"), ("opposite", -1, "s")):
        out = runs([shape("sphere", R) + hertz(mat, mu, e) + ["-impact_target", "particle", "-impact_normal_velocity", V, "-impact_spin", w, "-impact_target_spin", sign * w]
                    for mat in mats for w in ws])
        for k, mat in enumerate(mats):
            m = co.sphere_mass(R, co.MATERIALS[mat][2])
            for how, style in (("rigid", "--"), ("model", "-")):
                if how == "model" and sign < 0:
                    continue  # no slip: nothing for the model to add
                rs = [co.rigid_impact(co.Body(m, R, vz=-V, wy=w), co.Body(m, R, wy=sign * w), e, mu) if how == "rigid"
                      else co.reference(co.Body(m, R, vz=-V, wy=w), co.Body(m, R, wy=sign * w), mat, "hertz", mu, e) for w in fine]
                lab = f"{mat}, spins {sense}: model" if how == "model" else None
                axs[0].plot(fine, [r["wy"] for r in rs], style, color=COLORS[k], lw=1, label=lab)
                axs[1].plot(fine, [r["vx"] for r in rs], style, color=COLORS[k], lw=1)
            sims = out[k * len(ws):(k + 1) * len(ws)]
            axs[0].plot(ws, [s["angular_velocity"][1] for s in sims], mk, color=COLORS[k], ms=5, mfc="none" if sign < 0 else None, label=f"{mat}, spins {sense}: ReefDEM")
            axs[1].plot(ws, [s["velocity"][0] for s in sims], mk, color=COLORS[k], ms=5, mfc="none" if sign < 0 else None)
    dress(axs[0], "initial spin ω (rad/s)", "impactor's spin after ω'_y (rad/s)")
    dress(axs[1], "initial spin ω (rad/s)", "impactor's tangential velocity after v_x' (m/s)")
    axs[0].legend(fontsize=7)
    fig.suptitle("test 7: two identical spheres, R = 0.1 m, 0.4 m/s relative, μ = 0.4, e = 0.5 (dashed: rigid-body theory)", fontsize=10)
    save(fig, "chung_ooi_7.png")


force_time()
restitution()
oblique_plane_4()
oblique_plane_5()
spin_sweep(6, 0.1, 0.1, 0.2, ["al_alloy", "nylon"], 0.4, 0.5, [0.25, 0.5, 0.75, 1, 1.5, 2, 2.5, 3, 4, 5, 6, 8], target=False)
two_spheres_7()
spin_sweep(8, 0.1, 0.5, 0.2, ["al_alloy", "nylon"], 0.4, 0.5, [0.25, 0.5, 0.75, 1, 1.5, 2, 2.5, 3, 4, 5, 6, 8], target=True)
