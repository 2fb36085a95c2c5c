"""What the figure tests share: the tiny column of LS ellipsoids they draw, a figure script
run that returns its JSON line, and the check that a PNG is a real picture."""
import json
import os
import subprocess
import sys

import numpy as np

from reeftest import ENV, TINY_COLLAPSE


def ellipsoid_column(times="0"):
    """TINY_COLLAPSE with LS ellipsoids (semi-axes 2 x 1.4 x 1 mm) in a 12 x 8 x 12 mm column, about 50 grains."""
    over = {"-collapse_length": 0.012, "-collapse_depth": 0.008, "-collapse_height": 0.012, "-collapse_runout": 0.04,
            "-collapse_relax": 0.05, "-collapse_time": 0.5, "-collapse_pack": 30, "-collapse_profile_times": times}
    a = list(TINY_COLLAPSE)
    out = []
    for k in range(0, len(a), 2):
        if a[k] in ("-shape_type", "-shape_sphere_radius"):
            continue
        out += [a[k], over.get(a[k], a[k + 1])]
    return out + ["-collapse_box_height", 0.024, "-collapse_insert_thickness", 0.006,
                  "-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.002,0.0014,0.001",
                  "-shape_ls_spacing", 0.0004, "-shape_ls_nodes", 100]


def plot_json(script, args):
    """Runs a figure script; returns (returncode, its JSON line or None, stderr)."""
    p = subprocess.run([sys.executable, script] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV, timeout=300)
    nums = json.loads(p.stdout.strip().splitlines()[-1]) if p.returncode == 0 and p.stdout.strip() else None
    return p.returncode, nums, p.stderr


def png_ok(path):
    """A PNG of a real picture: a PNG header, some size, many colours, not one flat tone."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    if not os.path.exists(path):
        return False, "missing"
    head = open(path, "rb").read(8)
    img = mpimg.imread(path)[..., :3]
    rgb = (img.reshape(-1, 3) * 255).astype(np.int64)
    colours = len(np.unique((rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2]))  # one integer per colour: fast
    ok = head == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 10000 and img.shape[0] > 200 and img.shape[1] > 400 and colours > 50 and img.std() > 0.05
    return ok, f"{os.path.getsize(path)} B, {img.shape[1]}x{img.shape[0]}, {colours} colours, sd {img.std():.3f}"
