"""The paper's Fig. 19 and Figs. 21-24 from ex5's own outputs (scripts/plot_collapse_views.py,
docs/paper-figures.md) on the tiny column of LS ellipsoids of check_paper_figures.py (about 50
grains, seconds): a first run fills the packing, a second reuses it with -output_interval, so
its snapshots all lie after the gate. The script picks for each time the nearest snapshot (the
packing for t = 0), draws as many grains as the snapshot holds, reads the height and toe of
each view's profile as ex5 measured them (its progress lines, its summary), and fits the
summary's repose angle; the PNGs are real pictures. A run with only its last snapshot gives
profile-only views between; a file without surfaces draws centres; a missing file, profile,
snapshot, packing or gate time is a clear error naming the ex5 option.

usage: check_collapse_views.py EX5 scripts/plot_collapse_views.py
"""
import json
import os
import re
import shutil
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import check, close, finish, run  # noqa: E402
from figtest import ellipsoid_column, plot_json, png_ok  # noqa: E402

ex5, script = sys.argv[1], sys.argv[2]
TIMES = "0,0.1,0.2"  # -collapse_profile_times of both runs


def profiles(path):
    rows = [l.split(",") for l in open(path).read().splitlines()[1:] if l]
    out = {}
    for t, x, h in rows:
        out.setdefault(float(t), []).append((float(x), float(h)))
    return out


def toe_height(rows, d):
    """ex5's toe (end of the covered run h > d/2 from the back wall) and height (its highest point)."""
    x = np.array([r[0] for r in rows])
    h = np.array([r[1] for r in rows])
    w = x[1] - x[0]
    last = -1
    while last + 1 < len(h) and h[last + 1] > d / 2:
        last += 1
    return (last + 1) * w, float(h[: last + 1].max()) if last >= 0 else 0.0


def copy_without(src, dst, drop_group=(), drop_in_snapshots=()):
    with h5py.File(src, "r") as s, h5py.File(dst, "w") as d:
        for a, v in s.attrs.items():
            d.attrs[a] = v
        for k in s:
            if k in drop_group or (k.startswith("snapshot_") and "snapshot_" in drop_group):
                continue
            if k.startswith("snapshot_") and drop_in_snapshots:
                g = d.create_group(k)
                for a, v in s[k].attrs.items():
                    g.attrs[a] = v
                for n in s[k]:
                    if n not in drop_in_snapshots:
                        s[k].copy(n, g)
            else:
                s.copy(k, d)


with tempfile.TemporaryDirectory() as d:
    P = lambda n: os.path.join(d, n)  # noqa: E731
    base = ellipsoid_column(TIMES)
    # Run A fills the packing (its -output_file holds the last snapshot only); run B reuses it
    # with a snapshot every 1000 steps (0.04 s): a reused packing writes none before the gate.
    run(ex5, base + ["-collapse_packing", P("pk.h5"), "-output_file", P("a.h5"), "-collapse_profile", P("pa.csv"),
                     "-summary", P("sa.json"), "-options_left_error"])
    _, log = run(ex5, base + ["-collapse_packing", P("pk.h5"), "-output_file", P("b.h5"), "-output_interval", 1000,
                              "-collapse_profile", P("pb.csv"), "-summary", P("sb.json"), "-options_left_error"])
    s = json.load(open(P("sb.json")))
    check("a small column of ellipsoids, the packing reused", 20 <= s["n_particles"] <= 200 and s["lost"] == 0 and s["packing_reused"],
          f"{s['n_particles']} grains, {s['lost']} lost")
    tg = s["gate_time"]
    with h5py.File(P("b.h5"), "r") as f:
        snaps = sorted((float(f[k].attrs["time"]) - tg, k, f[k]["position"].shape[0], f[k]["surface/gid"][...]) for k in f if k.startswith("snapshot_"))
    with h5py.File(P("pk.h5"), "r") as f:
        n_pack = f["checkpoint/state"].shape[0]
    st = [t for t, *_ in snaps]
    check("b.h5: snapshots after the gate only, none at it, the last at the end", len(snaps) >= 4 and min(st) > 1e-7
          and abs(st[-1] - s["collapse_time"]) < 1e-9, f"{len(snaps)} at {[round(t, 4) for t in st]}")
    prof = profiles(P("pb.csv"))
    pt = sorted(prof)
    check("profile times: 0, 0.1, 0.2 and the end", pt[:3] == [0.0, 0.1, 0.2] and abs(pt[-1] - s["collapse_time"]) < 1e-8, str(pt))

    # The script with the packing for t = 0: each time's view from its nearest state.
    prefix = P("v")
    rc, nums, err = plot_json(script, [P("b.h5"), "--profile", P("pb.csv"), "--packing", P("pk.h5"), "--times", "0,0.1,0.2,end",
                          "--renderer", "matplotlib", "--out", prefix])
    check("script ran", rc == 0 and nums is not None, "" if rc == 0 else err[-2000:])
    nums = nums or {}
    views = nums.get("views", [])
    close("gate time = summary gate_time", nums.get("gate_time", -1), tg, atol=1e-12)
    check("four views", [v["requested"] for v in views] == [0.0, 0.1, 0.2, "end"], str([v.get("requested") for v in views]))
    cand = [(0.0, "packing pk.h5", n_pack)] + [(t, k, n) for t, k, n, _ in snaps]
    for v in views:
        T = st[-1] if v["requested"] == "end" else v["requested"]
        t, src, n = min(cand, key=lambda c: abs(c[0] - T))
        check(f"t = {v['requested']}: the nearest state ({src}, t = {t:.4f} s)", v.get("source") == src and abs(v.get("t", -1) - t) < 1e-12,
              f"got {v.get('source')} at {v.get('t')}")
        check(f"t = {v['requested']}: grains drawn = the state's ({n})", v.get("grains") == n == s["n_particles"], str(v.get("grains")))
        p = min(pt, key=lambda q: abs(q - t))
        check(f"t = {v['requested']}: profile of the nearest profile time {p}", v.get("profile_t") == p, str(v.get("profile_t")))
        L, H = toe_height(prof[p], s["mean_diameter"])
        close(f"t = {v['requested']}: runout = the profile's toe", v.get("runout", -1), L, rtol=1e-9)
        close(f"t = {v['requested']}: height = the profile's crest", v.get("height", -1), H, rtol=1e-12)
        m = re.search(rf"collapse: t {p:.3f} s after the gate, .*height ([0-9.]+) m, toe ([0-9.]+) m", log)
        if 0 < p < pt[-1]:
            check(f"t = {p}: height and toe as ex5 printed them", m is not None and abs(float(m.group(1)) - H) < 6e-5
                  and abs(float(m.group(2)) - L) < 6e-5, m.group(0) if m else "no progress line")
        check(f"t = {v['requested']}: its PNG", png_ok(v.get("file", ""))[0], png_ok(v.get("file", ""))[1])
    fin = nums.get("final", {})
    close("final runout = summary runout_length", fin.get("runout", -1), s["runout_length"], rtol=1e-8)
    close("final height = summary final_height", fin.get("height", -1), s["final_height"], rtol=1e-8)
    close("repose angle fitted from the profile = summary", fin.get("repose_angle", -1), s["repose_angle"], atol=1e-6)
    close("its R^2 = summary", fin.get("repose_fit_r2", -1), s["repose_fit_r2"], atol=1e-7)
    check("fit bins = summary", fin.get("fit_bins") == s["repose_fit_bins"], f"{fin.get('fit_bins')} / {s['repose_fit_bins']}")
    close("d = twice the profile bin = summary mean_diameter", nums.get("mean_diameter", -1), s["mean_diameter"], rtol=1e-7)
    f19 = nums.get("fig19", {})
    check("Fig. 19: the packing at the gate and the last snapshot", f19.get("initial", {}).get("source") == "packing pk.h5"
          and f19.get("initial", {}).get("t") == 0.0 and f19.get("deposit", {}).get("source") == snaps[-1][1]
          and f19["initial"]["grains"] == n_pack and f19["deposit"]["grains"] == snaps[-1][2], str(f19))
    want = [prefix + "_fig19.png"] + [v["file"] for v in views] + [prefix + "_fig21_sides.png", prefix + "_fig24_toe.png"]
    check("figures listed", nums.get("figures") == want, str(nums.get("figures")))
    check("one PNG per time, named by the time used", [os.path.basename(v["file"]) for v in views]
          == [f"v_fig21_t{v['t']:.3f}.png" for v in views], str([v.get("file") for v in views]))
    for p in (prefix + "_fig19.png", prefix + "_fig21_sides.png", prefix + "_fig24_toe.png"):
        ok, detail = png_ok(p)
        check(f"{os.path.basename(p)} is a picture", ok, detail)
    toe = nums.get("toe", {})
    close("Fig. 24: from 0.75 L_f", toe.get("x", [-1])[0], 0.75 * s["runout_length"], rtol=1e-8)
    close("Fig. 24: heights up to 3 d", toe.get("z", [0, -1])[1], 3 * s["mean_diameter"], rtol=1e-7)

    # Without the packing and without surfaces: t = 0 from the first snapshot after the gate,
    # grains drawn from their centres, the same counts and profile numbers.
    copy_without(P("b.h5"), P("pts.h5"), drop_group=("shapes",), drop_in_snapshots=("surface",))
    rc, n2, err = plot_json(script, [P("pts.h5"), "--profile", P("pb.csv"), "--times", "0,0.1,end", "--renderer", "matplotlib", "--out", P("pts")])
    check("centres only, no packing: runs with notes", rc == 0 and "no grain surfaces" in err and "no state at the gate" in err, err[-800:])
    n2 = n2 or {}
    v0 = (n2.get("views") or [{}])[0]
    check("t = 0 from the first snapshot after the gate", v0.get("source") == snaps[0][1] and abs(v0.get("t", -1) - snaps[0][0]) < 1e-12
          and n2.get("fig19", {}).get("initial", {}).get("source") == snaps[0][1], str(v0))
    check("same grains and profile numbers as with surfaces", [(v["grains"], v["runout"], v["height"]) for v in n2.get("views", [])[1:]]
          == [(v["grains"], v["runout"], v["height"]) for v in views[1:] if v["requested"] != 0.2])
    for p in n2.get("figures", []):
        ok, detail = png_ok(p)
        check(f"{os.path.basename(p)} (centres) is a picture", ok, detail)

    # Run A has its last snapshot only: between the gate (the packing) and the end, the
    # profile alone; a time after the end is left out.
    rc, n3, err = plot_json(script, [P("a.h5"), "--profile", P("pa.csv"), "--packing", P("pk.h5"), "--times", "0,0.1,5,end",
                        "--renderer", "matplotlib", "--out", P("a")])
    check("last snapshot only: runs", rc == 0 and n3 is not None, err[-800:])
    n3 = n3 or {}
    pa = profiles(P("pa.csv"))
    mid = [v for v in n3.get("views", []) if v["requested"] == 0.1]
    check("0.1: profile only, no grains", len(mid) == 1 and all(v["t"] is None and v["grains"] == 0 for v in mid), str(mid))
    for v in mid:
        L, H = toe_height(pa[v["profile_t"]], s["mean_diameter"])
        check(f"profile-only view {v['requested']}: its profile's toe and height", v["profile_t"] == v["requested"]
              and abs(v["runout"] - L) <= 1e-9 * L and v["height"] == H, str(v))
    check("time 5 left out: after the end", [x["requested"] for x in n3.get("dropped", [])] == [5.0] and "end" in n3["dropped"][0]["why"],
          str(n3.get("dropped")))

    # Errors: exit 2, naming the file and the ex5 option; nothing drawn.
    def fails(name, args, *words):
        rc, _, err = plot_json(script, args + ([] if "--renderer" in args else ["--renderer", "matplotlib"]) + ["--out", P("bad")])
        check(f"{name}: exit 2 naming {', '.join(words)}", rc == 2 and all(w in err for w in words), err.strip()[-600:])

    fails("missing run", [P("absent.h5"), "--profile", P("pb.csv")], "absent.h5: no such file", "-output_file")
    fails("missing profile", [P("b.h5"), "--profile", P("absent.csv")], "absent.csv: no such file", "-collapse_profile")
    open(P("bad.csv"), "w").write("t,phase,mean_speed\n0,fill,0.1\n")
    fails("not a profile", [P("b.h5"), "--profile", P("bad.csv")], "bad.csv", "t,x,h")
    copy_without(P("b.h5"), P("nosnap.h5"), drop_group=("snapshot_",))
    fails("no snapshot", [P("nosnap.h5"), "--profile", P("pb.csv")], "nosnap.h5 holds no snapshot", "-output_interval", "-output_file")
    fails("missing packing", [P("b.h5"), "--profile", P("pb.csv"), "--packing", P("absent-pk.h5")], "absent-pk.h5: no such file", "-collapse_packing")
    copy_without(P("b.h5"), P("nogate.h5"), drop_group=("fabric", "contacts_final"))
    fails("no gate time", [P("nogate.h5"), "--profile", P("pb.csv")], "nogate.h5 does not say when the gate opened", "--summary", "-summary")
    fails("bad times", [P("b.h5"), "--times", "0,soon"], "'soon'")
    if shutil.which("pvbatch") is None:
        fails("pvbatch asked for, none on PATH", [P("b.h5"), "--profile", P("pb.csv"), "--renderer", "pvbatch"], "no pvbatch on PATH")
    check("errors drew nothing", not any(x.startswith("bad_") for x in os.listdir(d)), str([x for x in os.listdir(d) if x.startswith("bad_")]))

finish()
