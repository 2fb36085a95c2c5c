"""ParaView draws the grains: a deposition of level-set ellipsoids is opened
with ParaView's own XDMF reader (pvbatch, off screen), which must find the
grain-surface grid of the last snapshot with every grain's vertices and
triangles (as many as /shapes holds times the grain count), within the box
the grains were dropped into, and render it to a PNG in which the grains
cover part of the picture. Exits 77 (ctest SKIP_RETURN_CODE) where ParaView
(pvbatch) or a display for it (DISPLAY or xvfb-run) is not installed."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from reeftest import run, check, finish

exe = sys.argv[1]
pvbatch = shutil.which("pvbatch")
xvfb = shutil.which("xvfb-run")
if not pvbatch or not (os.environ.get("DISPLAY") or xvfb):
    print("SKIP: ParaView's pvbatch (Debian package paraview) or a display (DISPLAY, xvfb-run) is not installed")
    sys.exit(77)

PV = r'''
import json, sys
from paraview.simple import *
from paraview import servermanager as sm
xmf, png = sys.argv[1], sys.argv[2]
r = XDMFReader(FileNames=[xmf])
r.UpdatePipelineInformation()
times = list(r.TimestepValues) if r.TimestepValues else [0.0]
r.UpdatePipeline(times[-1])
d = sm.Fetch(r)
blocks = []
def walk(o):
    if o.IsA("vtkMultiBlockDataSet"):
        for i in range(o.GetNumberOfBlocks()):
            if o.GetBlock(i) is not None:
                walk(o.GetBlock(i))
    else:
        tri = o.GetNumberOfCells() > 0 and o.GetCellType(0) == 5  # VTK_TRIANGLE
        blocks.append({"points": o.GetNumberOfPoints(), "cells": o.GetNumberOfCells(), "triangles": bool(tri), "bounds": list(o.GetBounds()),
                       "cell_arrays": [o.GetCellData().GetArrayName(i) for i in range(o.GetCellData().GetNumberOfArrays())]})
walk(d)
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [480, 360]
view.Background = [1, 1, 1]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
view.OrientationAxesVisibility = 0
disp = Show(r, view)
ColorBy(disp, ("CELLS", "gid"))
view.ViewTime = times[-1]
view.ResetCamera()
Render(view)
SaveScreenshot(png, view, ImageResolution=[480, 360])
print("PVRESULT " + json.dumps({"times": times, "blocks": blocks}))
'''

a, b, c = 0.003, 0.002, 0.0015
n = 12
with tempfile.TemporaryDirectory() as d:
    h5 = os.path.join(d, "dep.h5")
    run(exe, ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", f"{a},{b},{c}", "-shape_ls_nodes", 200, "-contact_type", "feng",
              "-contact_kn", "2e4", "-n_particles", n, "-dt", "1e-5", "-generator_random_orientation", "-monitor_interval", 0,
              "-steps", 200, "-output_interval", 200, "-output_file", h5])
    with h5py.File(h5, "r") as f:
        nv, nt = len(f["shapes/template_000/vertices"]), len(f["shapes/template_000/triangles"])
        pos = f["snapshot_000200/position"][...]
    script, png = os.path.join(d, "pv.py"), os.path.join(d, "grains.png")
    open(script, "w").write(PV)
    # A 24-bit screen (xvfb-run's default is 8-bit); a virtual X server that was not ready in time
    # (busy machines) makes pvbatch abort before it reads anything, so up to three tries.
    cmd = ([pvbatch] if os.environ.get("DISPLAY") else [xvfb, "-a", "-s", "-screen 0 1024x768x24", pvbatch]) + [script, h5[:-3] + ".xmf", png]
    for attempt in range(3):
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
        res = [l for l in p.stdout.splitlines() if l.startswith("PVRESULT ")]
        if res or "CreateAWindow" not in p.stdout:
            break
        print(f"pvbatch could not open its window (try {attempt + 1}), again")
    check("pvbatch read the .xmf", p.returncode == 0 and len(res) == 1, p.stdout[-2000:] if not res else "")
    if res:
        r = json.loads(res[0][9:])
        check("ParaView sees both snapshot times", len(r["times"]) == 2 and abs(r["times"][-1] - 200e-5) < 1e-12, str(r["times"]))
        surf = [bl for bl in r["blocks"] if bl["triangles"]]
        check("one triangle grid: the grains", len(surf) == 1, json.dumps(r["blocks"]))
        if surf:
            s = surf[0]
            check("ParaView's grain grid has every grain's vertices", s["points"] == n * nv, f"({s['points']} = {n} x {nv})")
            check("ParaView's grain grid has every grain's triangles", s["cells"] == n * nt, f"({s['cells']} = {n} x {nt})")
            lo, hi = pos.min(axis=0) - a, pos.max(axis=0) + a
            bx = s["bounds"]
            inside = all(lo[k] - 1e-6 <= bx[2 * k] and bx[2 * k + 1] <= hi[k] + 1e-6 for k in range(3))
            check("grain surfaces lie round the grain positions", inside, f"(bounds {bx})")
            check("ParaView sees the shape and gid of each triangle", {"shape", "gid"} <= set(s["cell_arrays"]), str(s["cell_arrays"]))
        import matplotlib.image
        img = matplotlib.image.imread(png)[:, :, :3]
        drawn = float(np.mean(np.any(np.abs(img - 1.0) > 0.02, axis=2)))  # not the white background
        check("the PNG shows the grains", 0.01 < drawn < 0.9, f"({100 * drawn:.1f} % of the pixels drawn)")
finish()
