"""An SH particle fitted to a level-set template (-shape_sh_from ls) keeps
the source's size and runs in ex1: the fitted volume gives the equivalent
size of the exact ellipsoid, and its wall contact has slope kn (the deepest-node depth: the geometric overlap)."""
import sys

from reeftest import summary, close, finish

exe = sys.argv[1]
a, b, c, kn = 0.005, 0.004, 0.003, 2.5e5
s = summary(exe, ["-shape_type", "sh", "-shape_sh_from", "ls", "-shsrc_shape_ls_from", "ellipsoid", "-shsrc_shape_ls_axes", f"{a},{b},{c}",
                  "-shsrc_shape_ls_spacing", 0.0002, "-contact_type", "linear", "-contact_kn", kn, "-contact_point_depth", "deepest", "-push_speed", 0.01, "-push_target", "wall"])
close("equivalent size = (8abc)^(1/3)", s["equivalent_size"], (8 * a * b * c) ** (1 / 3), rtol=0.005)
close("stiffness", s["stiffness_fit"], kn, rtol=0.01)
finish()
