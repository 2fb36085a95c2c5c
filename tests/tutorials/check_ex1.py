"""ex1 contact test: a sphere pushed at constant speed into another (or a
wall) with the linear law gives a straight force-overlap line of slope kn."""
import sys

from reeftest import summary, close, finish

exe, case = sys.argv[1], sys.argv[2]
kn = 2.5e5
args = ["-contact_type", "linear", "-contact_kn", kn, "-shape_sphere_radius", 0.0048, "-push_depth", 0.04]
if case == "sphere_particle":
    s = summary(exe, args + ["-push_target", "particle"])
elif case == "sphere_wall":
    s = summary(exe, args + ["-push_target", "wall", "-push_axis", "z"])
elif case == "sphere_sdf":  # the same contact through the node-to-surface SDF path
    s = summary(exe, args + ["-push_target", "particle", "-contact_sphere_analytic", "0", "-shape_sphere_nodes", 4000])
else:
    raise SystemExit(f"unknown case {case}")
tol = 0.05 if case == "sphere_sdf" else 0.01
close("stiffness fit", s["stiffness_fit"], kn, rtol=tol)
close("r2", s["r2"], 1.0, atol=1e-3)
close("max force = kn * max overlap", s["max_force"], kn * s["max_overlap"], rtol=tol)
finish()
