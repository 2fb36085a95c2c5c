"""Tiny column collapse (ex5) of a few hundred spheres: mass conserved, no grain lost,
the final profile monotone from crest to toe, repose angle and runout inside physical
bounds, the same summary on 1 and 2 ranks and from a reused packing; a calibration case
(other friction, smaller dt) reuses the packing and rests lower; SIGTERM in the fill
leaves no packing but the fill state of the last pack boundary, from which the next run
makes the uninterrupted run's collapse bit for bit (as after -collapse_wall_limit); in the
collapse SIGTERM leaves an incomplete summary; bad scenes (and packings of
another scene, law or a larger dt) are refused before any long phase.

usage: check_collapse.py EX5 [scripts/plot_collapse.py]
"""
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import ENV, TINY_COLLAPSE, check, close, finish, run  # noqa: E402

ex5 = sys.argv[1]
SCENE = TINY_COLLAPSE  # 3 mm spheres in a 30 x 15 x 30 mm column (reeftest.py)
# Keys that describe the collapse; they must not depend on the rank count or on reusing the packing.
PHYSICS = ["n_particles", "initial_height", "final_height", "runout_length", "repose_angle", "repose_fit_r2",
           "rest_time", "steps", "lost", "mass_initial", "mass_final", "contact_pairs", "wall_contacts"]

with tempfile.TemporaryDirectory() as d:
    pk = os.path.join(d, "packing.h5")

    def ex5run(name, extra, np=1, expect_ok=True):
        s = os.path.join(d, name + ".json")
        args = SCENE + ["-collapse_packing", pk, "-output_file", os.path.join(d, name + ".h5"),
                        "-collapse_profile", os.path.join(d, name + "_profile.csv"), "-summary", s] + extra
        rc, out = run(ex5, args + ["-options_left_error"], np=np, check=expect_ok)
        return (json.load(open(s)) if expect_ok else None), rc, out

    t0 = time.time()
    s1, _, out = ex5run("fresh", [])
    check("phases in the progress lines", all(p in out for p in ("fill: pack", "relax:", "trim:", "packing: written", "collapse: gate")))
    # Conservation and containment.
    check("no grain lost", s1["lost"] == 0 and s1["n_particles"] == s1["n_initial"], f"lost {s1['lost']}, {s1['n_initial']} -> {s1['n_particles']}")
    close("mass conserved", s1["mass_final"], s1["mass_initial"], rtol=1e-14)
    rho, r = 2780, 0.0015
    close("mass = n rho 4/3 pi r^3", s1["mass_initial"], s1["n_initial"] * rho * 4 / 3 * math.pi * r ** 3, rtol=1e-12)
    check("a few hundred grains", 200 <= s1["n_particles"] <= 800, str(s1["n_particles"]))
    # Column as asked: trimmed at H_i = 0.03 m (centres), so its surface lies within a radius of H_i.
    check("initial height within one radius of H_i", abs(s1["initial_height"] - 0.03) <= r, f"{s1['initial_height']:.5f} m")
    check("trim removed grains", s1["trimmed"] > 0, str(s1["trimmed"]))
    # Physics bounds: the column spreads and lowers; frictional spheres rest at 15-35 deg
    # (glass beads 22-28 deg); for a = 1, dL/L_i of granular collapses is about 1-1.5
    # (Lajeunesse et al. 2005: 1.2 a for a < 3), so 0.3..2.5 bounds it loosely.
    check("came to rest", s1["at_rest"] and 0 < s1["rest_time"] < 1.5, f"rest {s1['rest_time']:.3f} s")
    check("H_f <= H_i", s1["final_height"] <= s1["initial_height"] + 1e-12, f"{s1['final_height']:.4f} vs {s1['initial_height']:.4f}")
    check("repose angle in 15..35 deg", 15 <= s1["repose_angle"] <= 35, f"{s1['repose_angle']:.2f} deg")
    check("straight flank (R^2 > 0.9)", s1["repose_fit_r2"] > 0.9 and s1["repose_fit_bins"] >= 5, f"R^2 {s1['repose_fit_r2']:.3f} over {s1['repose_fit_bins']} bins")
    check("dL/L_i in 0.3..2.5", 0.3 <= s1["runout_ratio"] <= 2.5, f"{s1['runout_ratio']:.3f}")
    check("toe short of the floor's end", s1["runout_length"] < 0.03 + 0.09 - 0.003, f"L_f {s1['runout_length']:.4f} m")
    # Final profile: monotone from crest to toe up to grain-scale roughness (one radius).
    rows = [l.split(",") for l in open(os.path.join(d, "fresh_profile.csv")).read().split("\n")[1:] if l]
    tend = max(float(t) for t, _, _ in rows)
    check("profiles at 0, 0.2 s and the end", sorted({float(t) for t, _, _ in rows}) == [0.0, 0.2, tend])
    prof = [(float(x), float(h)) for t, x, h in rows if float(t) == tend]
    crest = max(range(len(prof)), key=lambda k: prof[k][1])
    toe = [k for k in range(len(prof)) if prof[k][0] < s1["runout_length"]][-1]
    rises = [prof[k + 1][1] - prof[k][1] for k in range(crest, toe)]
    check("profile monotone from crest to toe (rises < r)", max(rises) < r, f"largest rise {max(rises) * 1e3:.2f} mm over {toe - crest} bins")
    close("H_f is the profile's crest", s1["final_height"], prof[crest][1], rtol=1e-8)
    # Each phase's cost: its steps add up to the run's, the relax's are its time over dt,
    # the collapse's the summary's collapse_steps; walls and CPU times are positive.
    ph = s1["phases"]
    check("phases: steps add up", ph["setup"]["steps"] + ph["fill"]["steps"] + ph["relax"]["steps"] + ph["collapse"]["steps"] == s1["steps"],
          f"{[ph[k]['steps'] for k in ('setup', 'fill', 'relax', 'collapse')]} vs {s1['steps']}")
    check("phases: relax steps = relax_time / dt", abs(ph["relax"]["steps"] - s1["relax_time"] / s1["dt"]) < 0.5, f"{ph['relax']['steps']} vs {s1['relax_time'] / s1['dt']}")
    check("phases: collapse steps and grains", ph["collapse"]["steps"] == s1["collapse_steps"] and ph["collapse"]["grains"] == s1["n_particles"]
          and ph["fill"]["grains"] == s1["fill_grains"])
    check("phases: wall and CPU times positive", all(ph[k]["wall_seconds"] > 0 and ph[k]["cpu_seconds"] > 0 for k in ph), str(ph))
    print(f"fresh run {time.time() - t0:.1f} s")

    # The packing is reused (no fill) and gives the same collapse; so does a 2-rank run.
    s2, _, out = ex5run("reuse", [])
    check("packing reused", s2["packing_reused"] and "packing: reusing" in out and "fill: pack" not in out)
    t0 = time.time()
    s3, _, _ = ex5run("ranks2", [], np=2)
    print(f"2-rank collapse {time.time() - t0:.1f} s")
    for k in PHYSICS:
        check(f"reuse: same {k}", s2[k] == s1[k], f"{s2[k]} vs {s1[k]}")
        check(f"2 ranks: same {k}", s3[k] == s1[k], f"{s3[k]} vs {s1[k]}")

    # A calibration case on the same packing: the law's parameters change (mu 0.5 -> 0.2)
    # and dt gets smaller (a stiffer case needs that); the packing is reused, not refilled.
    t0 = time.time()
    s4, _, out = ex5run("mu02", ["-contact_mu", 0.2, "-dt", 3e-5])
    print(f"calibration case {time.time() - t0:.1f} s")
    check("calibration case reuses the packing", s4["packing_reused"] and "packing: reusing" in out and "fill: pack" not in out)
    check("calibration case runs at its smaller dt", abs(s4["dt"] - 3e-5) < 1e-15 and s4["n_initial"] == s1["n_initial"], f"dt {s4['dt']}, {s4['n_initial']} grains")
    # Less friction, a lower pile: the angle drops by more than the fit's own scatter
    # (R^2 > 0.9 over >= 5 bins) and the deposit runs further.
    check("mu 0.2 rests lower than mu 0.5", s4["repose_angle"] < s1["repose_angle"] - 2 and s4["runout_length"] > s1["runout_length"],
          f"{s4['repose_angle']:.2f} vs {s1['repose_angle']:.2f} deg, L_f {s4['runout_length']:.4f} vs {s1['runout_length']:.4f} m")

    # -collapse_relax_speed: the same fill, then a relax that ends once the mean speed is
    # under the bound, at a sample after the fill's shortest interval, well before 0.2 s.
    pk_rs, sp = os.path.join(d, "packing_rs.h5"), os.path.join(d, "rs_speed.csv")
    rc, out = run(ex5, SCENE + ["-collapse_packing", pk_rs, "-collapse_relax_speed", 0.002, "-collapse_speed", sp, "-summary", os.path.join(d, "rs.json"),
                                "-output_file", os.path.join(d, "rs.h5")])
    s5 = json.load(open(os.path.join(d, "rs.json")))
    rows = [l.split(",") for l in open(sp).read().split("\n")[1:] if l and l.split(",")[1] == "relax"]
    t_end = float(rows[-1][0])  # times are after the gate; the relax began relax_time before its last sample
    eligible = [float(v) for t, _, v in rows if float(t) >= t_end - s5["relax_time"] + 0.05 - 1e-9]  # past -collapse_fill_min_interval
    check("relax speed: said at rest", "relax: at rest after" in out, out[-300:])
    check("relax speed: ended between 0.05 s and 0.2 s", 0.05 <= s5["relax_time"] < 0.2 - 1e-9, f"{s5['relax_time']:.4f} s")
    check("relax speed: it ended at the first eligible sample under 0.002 m/s", eligible[-1] < 0.002 and all(v >= 0.002 for v in eligible[:-1]),
          f"{eligible[-4:]}")
    check("relax speed: the same fill", s5["fill_packs"] == s1["fill_packs"] and abs(s5["fill_time"] - s1["fill_time"]) < 1e-9 and abs(s1["relax_time"] - 0.2) < 1e-9,
          f"{s5['fill_packs']} vs {s1['fill_packs']} packs, fill {s5['fill_time']:.6f} vs {s1['fill_time']:.6f} s, full relax {s1['relax_time']:.6f} s")
    rc, out = run(ex5, SCENE + ["-collapse_relax_speed", -1, "-collapse_packing", os.path.join(d, "never.h5")], check=False)
    check("relax speed < 0 refused before the fill", rc != 0 and "-collapse_relax_speed must be a speed >= 0" in out and "fill: pack" not in out, out[-300:])

    # SIGTERM: in the fill no packing is written; in the collapse the state reached is
    # measured; both exit 128 + 15 with the summary marked incomplete.
    def terminated(name, packing, after, extra=()):
        """Runs ex5, sends SIGTERM once the lines starting with each of `after` have appeared in turn."""
        s = os.path.join(d, name + ".json")
        args = SCENE + ["-collapse_packing", packing, "-summary", s] + list(extra)
        p = subprocess.Popen([ex5] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)
        seen, wait = "", list(after)
        for line in p.stdout:
            seen += line
            if line.startswith(wait[0]):
                wait.pop(0)
                if not wait:
                    break
        p.send_signal(signal.SIGTERM)
        seen += p.stdout.read()
        rc = p.wait(timeout=120)
        summ = json.load(open(s)) if os.path.exists(s) else {}
        return rc, seen, summ

    pk2 = os.path.join(d, "interrupted.h5")
    rc, out, summ = terminated("term_fill", pk2, ["fill: pack 1 "])
    check("SIGTERM in the fill: exit 143", rc == 143, f"rc {rc}\n{out[-800:]}")
    check("SIGTERM in the fill: the phase says it stopped", "fill: stopped by signal 15" in out and "relax:" not in out, out[-400:])
    check("SIGTERM in the fill: summary incomplete, phase fill", summ.get("complete") is False and summ.get("interrupted_phase") == "fill", str(summ)[:300])
    check("SIGTERM in the fill: no packing left to reuse", not os.path.exists(pk2) and not os.path.exists(pk2 + ".part"))
    # ... but the fill state of the last pack boundary: the next run continues the fill there
    # and makes the very packing (and collapse) of the uninterrupted run.
    check("SIGTERM in the fill: the fill state is kept", os.path.exists(pk2 + ".fill.json"))
    def resumed(name, packing, extra=()):
        sj = os.path.join(d, name + ".json")
        _, o = run(ex5, SCENE + ["-collapse_packing", packing, "-summary", sj] + list(extra))
        return json.load(open(sj)), o
    s5, out = resumed("resumed", pk2)
    check("resumed fill says so", "fill: continuing from" in out and "packing: written" in out, out[-400:])
    check("resumed fill: the uninterrupted run's collapse, bit for bit", all(s5[k] == s1[k] for k in PHYSICS),
          str({k: (s5[k], s1[k]) for k in PHYSICS if s5[k] != s1[k]}))
    check("resumed fill: its state is gone once the packing is written", not os.path.exists(pk2 + ".fill.json") and not any(".fill-" in f for f in os.listdir(d)))
    # -collapse_wall_limit 0: the fill stops after its first pack (a batch job's time limit), cleanly.
    pk3 = os.path.join(d, "limited.h5")
    s6, out = resumed("limited", pk3, ["-collapse_wall_limit", 0])
    check("-collapse_wall_limit stops the fill at a pack boundary", s6.get("complete") is False and s6.get("interrupted_phase") == "fill" and s6.get("fill_packs") == 1
          and os.path.exists(pk3 + ".fill.json") and not os.path.exists(pk3), str(s6)[:300])
    s7, out = resumed("limited2", pk3)
    check("limited fill continued: the same collapse", all(s7[k] == s1[k] for k in PHYSICS), str({k: (s7[k], s1[k]) for k in PHYSICS if s7[k] != s1[k]}))
    check("limited fill continued: the fill's steps count both runs", s7["phases"]["fill"]["steps"] == s1["phases"]["fill"]["steps"]
          and s7["phases"]["setup"]["steps"] == 0, f"{s7['phases']['fill']['steps']} vs {s1['phases']['fill']['steps']}")
    size0 = os.path.getsize(pk)
    rc, out, summ = terminated("term_collapse", pk, ["collapse: gate", "step"], ["-monitor_interval", 500])
    check("SIGTERM in the collapse: exit 143", rc == 143, f"rc {rc}\n{out[-800:]}")
    check("SIGTERM in the collapse: summary incomplete, phase collapse, not at rest",
          summ.get("complete") is False and summ.get("interrupted_phase") == "collapse" and summ.get("at_rest") is False and summ.get("collapse_steps", 0) > 0, str(summ)[:300])
    check("SIGTERM in the collapse: the packing is untouched", os.path.getsize(pk) == size0)

    # Bad scenes: refused with a message naming the cause, before any phase runs.
    def refused(name, extra, words, packing=None):
        t0 = time.time()
        args = SCENE + ["-collapse_packing", packing or os.path.join(d, name + ".h5"), "-summary", os.path.join(d, name + ".json")] + extra
        rc, out = run(ex5, args, check=False)
        ok = rc != 0 and all(w in out for w in words) and "fill: pack" not in out and not os.path.exists(os.path.join(d, name + ".json"))
        check(f"refused: {name}", ok, f"rc {rc}, {time.time() - t0:.1f} s" + ("" if ok else "\n" + out[-1500:]))

    refused("box too small", ["-collapse_depth", 0.0025], ["too small for one grain", "-collapse_depth"])
    refused("height out of reach", ["-collapse_box_height", 0.035], ["cannot reach -collapse_height", "-collapse_box_height"])
    refused("packing of another scene", ["-collapse_length", 0.04], ["made for another scene", "collapse_length"], packing=pk)
    refused("packing of another grain", ["-shape_sphere_radius", 0.0014], ["made for another scene", "mean_template_volume"], packing=pk)
    # What a calibration case may not change: a larger dt, another law, the scene the checkpoint records.
    refused("packing at a larger dt", ["-dt", 5e-5], ["settled at dt", "-dt <="], packing=pk)
    refused("packing under another law", ["-contact_type", "hertz"], ["settled under -contact_type linear", "hertz"], packing=pk)
    refused("packing under other gravity", ["-gravity", "0,0,-5"], ["another scene", "gravity"], packing=pk)
finish()
