"""The paper's Figs. 25-27 from ex5's own outputs (scripts/plot_paper_figures.py,
docs/paper-figures.md) on a tiny column of LS ellipsoids (about 50 grains, seconds):
ex5 writes the grains' major axes into /fabric of -output_file, one unit vector per
grain, folded upwards, whose fabric tensor is the summary's; the script's numbers (mean
force, strong fraction and share, tensile fraction, mean elevation of the axes, speed
phases) agree with a direct computation from the HDF5 and the speed CSV; the force
network is sane (forces of the order of a grain's weight, strong contacts a minority
carrying more than their share); the three PNGs are real pictures; without /fabric
Fig. 26 is left out with a note; a missing /contacts_final, file or speed CSV is a clear
error naming the file and the ex5 option.

usage: check_paper_figures.py EX5 scripts/plot_paper_figures.py
"""
import json
import math
import os
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import check, close, finish, run  # noqa: E402
from figtest import ellipsoid_column, plot_json, png_ok  # noqa: E402

ex5, script = sys.argv[1], sys.argv[2]


with tempfile.TemporaryDirectory() as d:
    h5, speed, summ, pk, fs = (os.path.join(d, n) for n in ("run.h5", "speed.csv", "s.json", "packing.h5", "final.csv"))
    run(ex5, ellipsoid_column() + ["-collapse_packing", pk, "-output_file", h5, "-collapse_speed", speed, "-summary", summ,
                                   "-collapse_final_state", fs, "-options_left_error"])
    s = json.load(open(summ))
    check("a small column of ellipsoids", 20 <= s["n_particles"] <= 200 and s["lost"] == 0, f"{s['n_particles']} grains, {s['lost']} lost")
    # -collapse_final_state: every grain at the end, by gid, the deposit's grains (the major axes of /fabric's final_axes).
    fin = np.genfromtxt(fs, delimiter=",", names=True)
    check("final state: one row per grain, gids increasing", len(fin) == s["n_particles"] and bool((np.diff(fin["gid"]) > 0).all()), str(len(fin)))
    close("final state: the tallest grain centre is below H_f + one grain", float(fin["z"].max()), s["final_height"], atol=s["mean_diameter"])
    close("final state: the farthest grain centre is within a grain of L_f", float(fin["x"].max()), s["runout_length"], atol=s["mean_diameter"])
    q = np.stack([fin["qx"], fin["qy"], fin["qz"], fin["qw"]], axis=1)
    close("final state: unit quaternions", float(np.abs(np.linalg.norm(q, axis=1) - 1).max()), 0.0, atol=1e-9)

    # /fabric: one unit vector per grain at the gate and at the end, folded upwards; its
    # fabric tensor's diagonal is the summary's fabric_initial / fabric_final.
    with h5py.File(h5, "r") as f:
        check("/fabric and /contacts_final written", "fabric" in f and "contacts_final" in f, str(list(f.keys())))
        ax0, ax1 = f["fabric/initial_axes"][...], f["fabric/final_axes"][...]
        fa = dict(f["fabric"].attrs)
        g = f["contacts_final"]
        F, N, pairs = g["force"][...], g["normal"][...], int(g.attrs["pairs"])
    check("initial_axes: n_initial x 3", ax0.shape == (s["n_initial"], 3), str(ax0.shape))
    check("final_axes: n_particles x 3", ax1.shape == (s["n_particles"], 3), str(ax1.shape))
    check("grain counts as attributes", fa["initial_grains"] == s["n_initial"] and fa["final_grains"] == s["n_particles"], str(fa))
    close("initial_time is the gate's opening", float(fa["initial_time"]), s["gate_time"], atol=1e-12)
    close("final_time is the gate time + collapse time", float(fa["final_time"]), s["gate_time"] + s["collapse_time"], atol=1e-9)
    for name, a in (("initial", ax0), ("final", ax1)):
        close(f"{name} axes are unit vectors (max |1 - |n||)", float(np.abs(np.linalg.norm(a, axis=1) - 1).max()), 0.0, atol=1e-12)
        check(f"{name} axes folded upwards (n_z >= 0)", bool((a[:, 2] >= 0).all()))
        diag = (a * a).mean(axis=0)
        for k, c in enumerate("xyz"):
            close(f"{name} <n_{c} n_{c}> = summary fabric_{name}[{k}]", float(diag[k]), s[f"fabric_{name}"][k], atol=1e-12)

    # The script on the run: three PNGs and the numbers, against a direct computation.
    prefix = os.path.join(d, "paper")
    rc, nums, err = plot_json(script, [h5, "--speed", speed, "--out", prefix])
    check("script ran", rc == 0 and nums is not None, "" if rc == 0 else err[-2000:])
    nums = nums or {}
    fm = np.linalg.norm(F, axis=1)
    mean = fm.mean()
    strong = fm > mean
    check("contacts = /contacts_final pairs = summary contact_pairs", nums.get("contacts") == pairs == s["contact_pairs"] == len(fm) > 0,
          f"{nums.get('contacts')} / {pairs} / {s['contact_pairs']}")
    check("wall contacts = summary", nums.get("wall_contacts") == s["wall_contacts"])
    close("mean force", nums.get("mean_force", -1), float(mean), rtol=1e-9)
    close("sum of |f|", nums.get("force_sum", -1), float(fm.sum()), rtol=1e-9)
    close("strong fraction", nums.get("strong_fraction", -1), float(strong.mean()), rtol=1e-9)
    close("force share of the strong contacts", nums.get("strong_force_share", -1), float(fm[strong].sum() / fm.sum()), rtol=1e-9)
    close("tensile fraction (f.n < 0)", nums.get("tensile_fraction", -1), float(((F * N).sum(axis=1) < 0).mean()), atol=1e-12)
    for name, a in (("initial", ax0), ("final", ax1)):
        el = float(np.degrees(np.arcsin(np.minimum(np.abs(a[:, 2]), 1))).mean())
        close(f"mean elevation {name} (deg)", nums.get(f"elevation_{name}", -1), el, atol=1e-9)
        close(f"summary major_axis_elevation_{name} = the axes' mean elevation", s.get(f"major_axis_elevation_{name}", -1), el, atol=1e-9)
        check(f"mean elevation {name} in (0, 90) deg", 0 < el < 90, f"{el:.2f}")
    close("isotropic reference elevation = 90 - 180/pi deg", nums.get("elevation_isotropic", -1), 90 - 180 / math.pi, atol=1e-9)
    # Sanity of the network: forces positive and of the order of a grain's weight (a column of a
    # few grains: 0.1 to 100 weights), the strong contacts a minority that carries more than its share.
    W = s["mass_final"] / s["n_particles"] * 9.81
    check("sum of |f| > 0", fm.sum() > 0, f"{fm.sum():.3g} N")
    check("mean force 0.1..100 grain weights", 0.1 * W < mean < 100 * W, f"<f> = {mean / W:.2f} W")
    sf, sh = nums.get("strong_fraction", 0), nums.get("strong_force_share", 0)
    check("strong fraction in (0, 1), below a half", 0 < sf < 0.5, f"{sf:.3f}")
    check("strong contacts carry more than their share", sf < sh < 1, f"{sh:.3f} of the force on {sf:.3f} of the contacts")
    check("most contacts compressive", nums.get("tensile_fraction", 1) < 0.5, f"{nums.get('tensile_fraction')}")
    # Fig. 25's numbers from the CSV.
    rows = [l.split(",") for l in open(speed).read().splitlines()[1:] if l]
    col = [(float(t), p, float(v)) for t, p, v in rows]
    sp = nums.get("speed", {})
    check("speed samples = CSV rows", sp.get("samples") == len(col), f"{sp.get('samples')} / {len(col)}")
    for ph in ("fill", "relax", "collapse"):
        ts = [t for t, p, _ in col if p == ph]
        check(f"phase {ph}: time range", ts and sp.get(ph) == [min(ts), max(ts)], f"{sp.get(ph)}")
    close("collapse peak speed", sp.get("collapse_peak_speed", -1), max(v for _, p, v in col if p == "collapse"), rtol=1e-12)
    check("relax before the gate, collapse after", sp.get("relax", [1, 1])[1] <= 0 < sp.get("collapse", [0, 0])[0])
    for fig in ("fig25_speed", "fig26_axes", "fig27_forces"):
        ok, detail = png_ok(f"{prefix}_{fig}.png")
        check(f"{fig}.png is a picture", ok, detail)
    check("figures listed", nums.get("figures") == [f"{prefix}_{x}.png" for x in ("fig25_speed", "fig26_axes", "fig27_forces")])

    # Without /fabric (spheres, older runs): Fig. 26 left out with a note, the rest drawn.
    old = os.path.join(d, "old.h5")
    with h5py.File(h5, "r") as src, h5py.File(old, "w") as dst:
        for k in src:
            if k != "fabric":
                src.copy(k, dst)
    rc, n2, err = plot_json(script, [old, "--out", os.path.join(d, "old")])
    note26 = [l for l in err.splitlines() if "no /fabric" in l]
    check("without /fabric: runs, notes Fig. 26 left out", rc == 0 and note26 and "Fig. 26 left out" in note26[0], note26[0] if note26 else err[-500:])
    check("without /fabric: no elevation, same forces, only Fig. 27", n2 is not None and "elevation_initial" not in n2
          and n2.get("mean_force") == nums.get("mean_force") and n2.get("figures") == [os.path.join(d, "old") + "_fig27_forces.png"]
          and not os.path.exists(os.path.join(d, "old_fig26_axes.png")), str(n2))

    # A run without the contact network (-collapse_contacts 0; snapshots only): a clear error.
    noc = os.path.join(d, "nocontacts.h5")
    run(ex5, ellipsoid_column() + ["-collapse_packing", pk, "-output_file", noc, "-collapse_contacts", 0, "-output_interval", 2000, "-options_left_error"])
    with h5py.File(noc, "r") as f:
        check("-collapse_contacts 0 writes neither group", "contacts_final" not in f and "fabric" not in f, str(list(f.keys())))
    rc, n3, err = plot_json(script, [noc, "--out", os.path.join(d, "noc")])
    check("missing /contacts_final: exit 2, names file, group and option", rc == 2 and noc in err and "/contacts_final" in err
          and "-collapse_contacts" in err and "-output_file" in err, err.strip())
    check("missing /contacts_final: nothing drawn", not any(x.startswith("noc_") for x in os.listdir(d)))
    rc, _, err = plot_json(script, [os.path.join(d, "absent.h5")])
    check("missing file: exit 2, names it and -output_file", rc == 2 and "absent.h5: no such file" in err and "-output_file" in err, err.strip())
    rc, _, err = plot_json(script, [h5, "--speed", os.path.join(d, "absent.csv"), "--out", os.path.join(d, "x")])
    check("missing speed CSV: exit 2, names it and -collapse_speed", rc == 2 and "absent.csv: no such file" in err and "-collapse_speed" in err, err.strip())

finish()
