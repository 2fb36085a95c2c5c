"""Oblique impacts in gross sliding of grains landing on a face or a flat side.

Where a contact slides throughout the impact, Coulomb's law fixes the
tangential impulse at mu J_n whatever the stiffnesses and the shape, so the
centre velocities obey (rigid-body impulse theory, Chung & Ooi 2011 test 4)

    e_t = v_t' / v_t = 1 - mu (1 + e_n) / tan(theta),  e_n = -v_n' / v_n,

with e_n the measured normal restitution (a face that rocks may return more or
less than the dashpot's restitution). A face is many times stiffer in the normal
direction than a point (its force follows the intruding area), and the
friction must follow: each node's tangential stiffness is k_t/k_n of its share
of the normal stiffness (docs/contact.md "Friction"). Checked here for LS cubes
and boxes landing on a face and LS/SH ellipsoids landing on their flat side,
under one law (argv[2]), at 70 and 80 degrees and two friction coefficients:
e_t within 0.02 of the formula, and no grain leaves with more translational
energy than it brought.

usage: check_oblique_faces.py EX2 feng|linear|hertz"""
import math
import sys

from reeftest import summary, close, check, finish

exe, law = sys.argv[1], sys.argv[2]
LAWS = {
    "feng": ["-contact_type", "feng", "-contact_kn", "2e5", "-contact_kt", "1e5", "-contact_damping_ratio", "0.1"],
    "linear": ["-contact_type", "linear", "-contact_kn", "2e5", "-contact_kt", "1e5", "-contact_damping_ratio", "0.1"],
    "hertz": ["-contact_type", "hertz", "-contact_E", "5e7", "-contact_nu", "0.3", "-contact_damping_ratio", "0.1"],
}
SHAPES = {
    "LS cube (half side 4 mm)": ["-shape_type", "ls", "-shape_ls_from", "box", "-shape_ls_axes", "0.004,0.004,0.004", "-shape_ls_nodes", "3000"],
    "LS box 5 x 4 x 3 mm": ["-shape_type", "ls", "-shape_ls_from", "box", "-shape_ls_axes", "0.005,0.004,0.003", "-shape_ls_nodes", "3000"],
    "LS ellipsoid 5 x 5 x 2 mm": ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.005,0.005,0.002", "-shape_ls_nodes", "3000"],
    "SH ellipsoid 5 x 5 x 2 mm": ["-shape_type", "sh", "-shape_sh_from", "ellipsoid", "-shape_sh_axes", "0.005,0.005,0.002", "-shape_sh_nodes", "2000"],
}

for name, shape in SHAPES.items():
    for theta, mu in ((70, 0.3), (80, 0.6)):
        s = summary(exe, ["-impact_target", "wall", "-impact_speed", 1, "-impact_angle", theta, "-contact_mu", mu,
                          "-material_density", 2700] + shape + LAWS[law])
        en, et = s["restitution_normal"], s["restitution_tangential"]
        t = math.radians(theta)
        close(f"{law}, {name}, theta {theta}, mu {mu}: e_t (e_n {en:.4f})", et, 1 - mu * (1 + en) / math.tan(t), atol=0.02)
        # Translational energy after over before, per unit mass and speed^2.
        ratio = (en * math.cos(t)) ** 2 + (et * math.sin(t)) ** 2
        check(f"{law}, {name}, theta {theta}: translational energy out / in = {ratio:.4f} <= 1", ratio <= 1)
finish()
