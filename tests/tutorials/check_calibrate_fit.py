"""scripts/calibrate --fit (docs/calibration.md).

usage: check_calibrate_fit.py fake2            the stand-in with two parameters: mu and the rolling
                                               resistance recovered from angle and runout; a parameter
                                               the response ignores said not identifiable
       check_calibrate_fit.py fake             a stand-in ex5 with a known response: a hidden mu is
                                               recovered, a saturated target gives a one-sided
                                               interval, an unreachable one is said; a rerun resumes
       check_calibrate_fit.py bad EX5          bad input stops with a clear message before any collapse
       check_calibrate_fit.py ex5 EX5          the tiny collapse end to end: fit.json, fit.png and a
                                               calibrated.opts that runs
"""
import json
import os
import stat
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import ENV, TINY_COLLAPSE, check, finish, run  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CALIBRATE = os.path.join(ROOT, "scripts", "calibrate")

# The stand-in: repose angle 12 + 22 (1 - exp(-mu / 0.15)) deg (saturates at 34 deg above mu 0.5),
# plus an offset of the packing (its -generator_seed, kept in the packing file) and a small
# chaotic part; -help lists what it reads; an option it does not know stops it (exit 2).
FAKE = r'''#!/usr/bin/python3
import json, math, os, sys
KNOWN = {"-contact_mu": "0.7", "-contact_damping_ratio": "0.3", "-contact_rolling_mu": "0", "-generator_seed": "1", "-collapse_packing": "",
         "-collapse_profile": "", "-output_file": "", "-summary": "", "-collapse_wall_limit": "-1"}
opts, a, help_ = {}, sys.argv[1:], False
def take(k, v):
    if k not in KNOWN:
        print(f"-options_left_error: option {k} was set but never used; stopped before the run"); sys.exit(2)
    opts[k] = v
i = 0
while i < len(a):
    if a[i] == "-options_file":
        for l in open(a[i + 1]):
            s = l.split("#")[0].split()
            if s: take(s[0], s[1] if len(s) > 1 else "")
        i += 2
    elif a[i] in ("-help", "-options_left_error"):
        help_ |= a[i] == "-help"; i += 1
    else:
        take(a[i], a[i + 1]); i += 2
if help_:
    for k, v in KNOWN.items(): print(f"  {k} <{v}>: stand-in option")
mu = float(opts.get("-contact_mu", 0.7))
pk = opts["-collapse_packing"]
if os.path.exists(pk):
    seed = int(open(pk).read())
else:
    seed = int(opts.get("-generator_seed", 1))
    open(pk, "w").write(str(seed))
if float(opts.get("-collapse_wall_limit", -1)) >= 0:
    print("fill: -collapse_wall_limit reached after pack 1"); sys.exit(0)
off = [0.0, 1.5, -1.0, 0.5, -0.7][seed % 5]
rr = float(opts.get("-contact_rolling_mu", 0))  # steepens the deposit and shortens the runout, in other proportions than mu
theta = 12 + 22 * (1 - math.exp(-mu / 0.15)) + 40 * rr + off + 0.2 * math.sin(1000 * mu * seed)
s = {"repose_angle": theta, "repose_fit_r2": 0.95, "runout_ratio": 0.8 + 3 * math.exp(-mu / 0.2) - 2 * rr, "final_height": 0.04,
     "at_rest": True, "n_particles": 113, "complete": True}
json.dump(s, open(opts["-summary"], "w"))
# The final profile: a flat top of 40 mm, then a flank at the repose angle down to the toe.
if opts.get("-collapse_profile"):
    toe = 0.05 + 0.05 * s["runout_ratio"]
    with open(opts["-collapse_profile"], "w") as f:
        f.write("t,x,h\n")
        for i in range(60):
            x = i * 0.0045
            f.write(f"1.0,{x},{min(0.04, max(0.0, (toe - x) * math.tan(math.radians(theta))))}\n")
'''


def fit(args, expect=0):
    p = subprocess.run(["/usr/bin/python3", CALIBRATE] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, env=ENV, timeout=1800)
    print(p.stdout[-1500:])
    return p.returncode, p.stdout


def theta(mu, seeds=(1, 2)):
    import math
    off = {1: 1.5, 2: -1.0}
    return sum(12 + 22 * (1 - math.exp(-mu / 0.15)) + off[s] + 0.2 * math.sin(1000 * mu * s) for s in seeds) / len(seeds)


def fake(d):
    exe = os.path.join(d, "ex5")
    open(exe, "w").write(FAKE)
    os.chmod(exe, os.stat(exe).st_mode | stat.S_IXUSR)
    base = os.path.join(d, "base.opts")
    open(base, "w").write("# stand-in base\n-contact_mu 0.7\n-contact_damping_ratio 0.3\n")
    common = ["--vary", "contact_mu=0.05:0.9", "--base", base, "--exe", exe, "--packings", 2, "--budget", 32, "--jobs", 2]

    # A hidden mu = 0.2: the target is the mean over the two packings at 0.2.
    t = theta(0.2)
    rc, out = fit(["--fit", f"repose_angle={t}:0.5", "--out", os.path.join(d, "hidden")] + common)
    r = json.load(open(os.path.join(d, "hidden", "fit.json")))
    check("hidden mu: ran", rc == 0, out[-300:])
    check("hidden mu 0.2 recovered within 0.08", r["value"] is not None and abs(r["value"] - 0.2) <= 0.08, f"{r['value']} {r['interval']}")
    check("its 90 % interval holds 0.2, two-sided", r["interval"][0] <= 0.2 <= r["interval"][1] and not r["one_sided"], str(r["interval"]))
    check("at most 32 collapses", r["evaluations"] <= 32, str(r["evaluations"]))
    check("fit.json lists the points with per-packing summaries", len(r["points"]) * 2 == r["evaluations"]
          and all(len(p["summaries"]) == 2 for p in r["points"]))
    opts = open(os.path.join(d, "hidden", "calibrated.opts")).read()
    check("calibrated.opts: the base's mu commented, the fitted one set", "# -contact_mu 0.7" in opts and f"-contact_mu {r['value']:.6g}" in opts)
    check("fit.png written", os.path.getsize(os.path.join(d, "hidden", "fit.png")) > 10000)
    # calibrated.opts runs as is (the stand-in reads it like ex5).
    rc2, _ = run(exe, ["-options_file", os.path.join(d, "hidden", "calibrated.opts"), "-collapse_packing", os.path.join(d, "hidden", "packing-1.h5"),
                       "-summary", os.path.join(d, "c.json")], check=False)
    check("calibrated.opts runs", rc2 == 0 and json.load(open(os.path.join(d, "c.json")))["repose_angle"] > 0)
    # A rerun continues: nothing is run again.
    rc, out = fit(["--fit", f"repose_angle={t}:0.5", "--out", os.path.join(d, "hidden")] + common)
    r2 = json.load(open(os.path.join(d, "hidden", "fit.json")))
    check("rerun resumes (0 collapses run now, same value)", rc == 0 and r2["collapses_run_now"] == 0 and r2["value"] == r["value"],
          f"{r2['collapses_run_now']} {r2['value']}")
    # An interrupted evaluation (one packing's summary missing) is completed, nothing else rerun.
    last = os.path.join(d, "hidden", r["points"][-1]["folder"], "p2", "summary.json")
    os.remove(last)
    rc, out = fit(["--fit", f"repose_angle={t}:0.5", "--out", os.path.join(d, "hidden")] + common)
    r3 = json.load(open(os.path.join(d, "hidden", "fit.json")))
    check("an interrupted evaluation is completed (1 collapse run now, same value)", rc == 0 and r3["collapses_run_now"] == 1
          and os.path.exists(last) and r3["value"] == r["value"], f"{r3['collapses_run_now']} {r3['value']}")
    # Other settings in the same folder are refused.
    rc, out = fit(["--fit", f"repose_angle={t}:0.5", "--out", os.path.join(d, "hidden")] + common[:1] + ["contact_mu=0.05:0.8"] + common[2:])
    check("another box in the same folder: refused", rc not in (0, 3) and "holds evaluations of another fit" in out)

    # A measured profile: the mean of the two packings' final profiles at mu 0.2 (from the stand-in).
    prof = os.path.join(d, "measured.csv")
    hs = []
    for k in (1, 2):
        pk = os.path.join(d, f"pk{k}")
        run(exe, ["-options_file", base, "-generator_seed", k, "-contact_mu", 0.2, "-collapse_packing", pk,
                  "-collapse_profile", pk + ".csv", "-summary", pk + ".json"])
        hs.append([l.split(",")[1:] for l in open(pk + ".csv").read().split("\n")[1:] if l])
    with open(prof, "w") as f:
        f.write("x,h\n")
        for a, b in zip(*hs):
            f.write(f"{a[0]},{(float(a[1]) + float(b[1])) / 2}\n")
    rc, out = fit(["--profile", prof + ":0.002", "--out", os.path.join(d, "profile")] + common)
    r = json.load(open(os.path.join(d, "profile", "fit.json")))
    check("profile: mu 0.2 recovered within 0.08, interval holds it", rc == 0 and abs(r["value"] - 0.2) <= 0.08
          and r["interval"][0] <= 0.2 <= r["interval"][1], f"{r['value']} {r['interval']}")
    check("profile: six stations fitted", len(r["target"]) == 6 and all(t["name"].startswith("h(") for t in r["target"]))

    # In the saturated range: a one-sided interval, mu >= something, upper bound at the box's edge.
    rc, out = fit(["--fit", "repose_angle=33.9:0.5", "--out", os.path.join(d, "sat")] + common)
    r = json.load(open(os.path.join(d, "sat", "fit.json")))
    check("saturated target: one-sided lower bound", rc == 0 and r["one_sided"] and r["kind"] == "lower bound" and r["interval"][1] == 0.9
          and r["value"] is None, f"{r['kind']} {r['interval']}")
    check("saturated target: bound in the saturated range", 0.3 <= r["interval"][0] <= 0.8, str(r["interval"]))
    check("saturated target: the message says >=", "contact_mu >=" in out)

    # Above anything reachable: said, nothing fitted, exit 3, few collapses.
    rc, out = fit(["--fit", "repose_angle=45", "--out", os.path.join(d, "high")] + common)
    r = json.load(open(os.path.join(d, "high", "fit.json")))
    check("unreachable target: exit 3, said", rc == 3 and not r["reachable"] and r["value"] is None and "above anything" in r["message"], r.get("message", ""))
    check("unreachable target: stopped after the first design", r["evaluations"] <= 12, str(r["evaluations"]))
    check("unreachable target: no calibrated.opts", not os.path.exists(os.path.join(d, "high", "calibrated.opts")))


def theta2(mu, rr, seeds=(1, 2)):
    import math
    off = {1: 1.5, 2: -1.0}
    return sum(12 + 22 * (1 - math.exp(-mu / 0.15)) + 40 * rr + off[s] + 0.2 * math.sin(1000 * mu * s) for s in seeds) / len(seeds)


def fake2(d):
    """Two parameters: mu and the rolling resistance from the angle and the runout (both
    recovered); mu and a damping ratio the response ignores, from the angle alone (the fit
    says the damping is not identifiable, and still finds mu)."""
    import math
    exe = os.path.join(d, "ex5")
    open(exe, "w").write(FAKE)
    os.chmod(exe, os.stat(exe).st_mode | stat.S_IXUSR)
    base = os.path.join(d, "base.opts")
    open(base, "w").write("# stand-in base\n-contact_mu 0.7\n-contact_rolling_mu 0.1\n-contact_damping_ratio 0.3\n")
    common = ["--base", base, "--exe", exe, "--packings", 2, "--budget", 48, "--jobs", 2]
    mu, rr = 0.2, 0.1
    t, ro = theta2(mu, rr), 0.8 + 3 * math.exp(-mu / 0.2) - 2 * rr
    rc, out = fit(["--fit", f"repose_angle={t}:0.5", "--fit", f"runout_ratio={ro}:0.02", "--vary", "contact_mu=0.05:0.9",
                   "--vary", "contact_rolling_mu=0.0:0.3", "--out", os.path.join(d, "two")] + common)
    r = json.load(open(os.path.join(d, "two", "fit.json")))
    check("two parameters: ran", rc == 0, out[-300:])
    check("two parameters: names and kinds", r["parameter"] == ["contact_mu", "contact_rolling_mu"] and r["identifiable"] == [True, True], f"{r['kind']}")
    check("two parameters: mu 0.2 recovered within 0.08, interval holds it", abs(r["value"][0] - mu) <= 0.08 and r["interval"][0][0] <= mu <= r["interval"][0][1],
          f"{r['value']} {r['interval']}")
    check("two parameters: rolling 0.1 recovered within 0.05, interval holds it", abs(r["value"][1] - rr) <= 0.05 and r["interval"][1][0] <= rr <= r["interval"][1][1],
          f"{r['value']} {r['interval']}")
    check("two parameters: at most 48 collapses", r["evaluations"] <= 48, str(r["evaluations"]))
    check("two parameters: a 2 x 2 posterior correlation", len(r["posterior_correlation"]) == 2 and abs(r["posterior_correlation"][0][1]) <= 1)
    opts = open(os.path.join(d, "two", "calibrated.opts")).read()
    check("two parameters: calibrated.opts sets both", f"-contact_mu {r['value'][0]:.6g}" in opts and f"-contact_rolling_mu {r['value'][1]:.6g}" in opts)

    rc, out = fit(["--fit", f"repose_angle={theta2(0.2, 0.1)}:0.5", "--vary", "contact_mu=0.05:0.9", "--vary", "contact_damping_ratio=0.05:0.9",
                   "--out", os.path.join(d, "damp")] + common)
    r = json.load(open(os.path.join(d, "damp", "fit.json")))
    check("an ignored parameter: ran", rc == 0, out[-300:])
    check("an ignored parameter: the damping is said not identifiable", r["kind"][1] == "unconstrained" and r["identifiable"][1] is False
          and "contact_damping_ratio is not identifiable" in out, f"{r['kind']}")
    check("an ignored parameter: mu still recovered within 0.08", r["kind"][0] == "two-sided" and abs(r["value"][0] - 0.2) <= 0.08, f"{r['value']}")


def bad(d, ex5):
    base = os.path.join(d, "tiny.opts")
    write_tiny(base)
    common = ["--base", base, "--exe", ex5, "--packings", 1, "--budget", 4]

    def refused(name, args, *words):
        out_dir = os.path.join(d, name.replace(" ", "_"))
        rc, out = fit(args + ["--out", out_dir] + common)
        ran = os.path.isdir(os.path.join(out_dir, "evals"))
        check(f"{name}: refused", rc not in (0, 3) and all(w in out for w in words) and not ran, out[-400:])

    refused("unknown parameter", ["--fit", "repose_angle=25", "--vary", "contact_muu=0.1:0.9"], "unknown parameter contact_muu", "-help")
    refused("empty range", ["--fit", "repose_angle=25", "--vary", "contact_mu=0.5:0.5"], "range is empty")
    refused("inverted range", ["--fit", "repose_angle=25", "--vary", "contact_mu=0.9:0.1"], "range is inverted")
    refused("no range", ["--fit", "repose_angle=25", "--vary", "contact_mu=0.1"], "expected NAME=LO:HI")
    refused("impossible target", ["--fit", "repose_angle=95", "--vary", "contact_mu=0.1:0.9"], "no collapse can give this")
    refused("unknown summary", ["--fit", "angle=25", "--vary", "contact_mu=0.1:0.9"], "not a summary that can be fitted")
    bad_base = os.path.join(d, "bad.opts")
    open(bad_base, "w").write(open(base).read() + "-contact_kn -5\n")
    rc, out = fit(["--fit", "repose_angle=25", "--vary", "contact_mu=0.1:0.9", "--out", os.path.join(d, "badbase"),
                   "--base", bad_base, "--exe", ex5, "--packings", 1, "--budget", 4])
    check("a base that does not run: refused", rc not in (0, 3) and "the base does not run" in out and "-contact_kn must be a positive" in out
          and not os.path.isdir(os.path.join(d, "badbase", "evals")), out[-400:])


def write_tiny(path):
    with open(path, "w") as f:
        f.write("# the tiny collapse of tests/tutorials/reeftest.py\n")
        for k, v in zip(TINY_COLLAPSE[::2], TINY_COLLAPSE[1::2]):
            f.write(f"{k} {v}\n")


def real(d, ex5):
    base = os.path.join(d, "tiny.opts")
    write_tiny(base)
    out_dir = os.path.join(d, "fit")
    rc, out = fit(["--fit", "repose_angle=24:2", "--vary", "contact_mu=0.1:0.9", "--base", base, "--exe", ex5,
                   "--packings", 1, "--budget", 5, "--jobs", 1, "--out", out_dir])
    check("ran (or said unreachable)", rc in (0, 3), out[-300:])
    r = json.load(open(os.path.join(out_dir, "fit.json")))
    check("fit.json: 5 collapses at most, one summary each", r["evaluations"] <= 5 and all(len(p["summaries"]) == 1 for p in r["points"]),
          str(r["evaluations"]))
    check("fit.json: angles of a collapse", all(5 < p["summaries"][0]["repose_angle"] < 50 for p in r["points"]))
    check("fit.json: parameter, box", r["parameter"] == "contact_mu" and r["box"]["contact_mu"] == [0.1, 0.9])
    if rc == 0:
        lo, hi = r["interval"]
        check("interval inside the box", 0.1 <= lo <= hi <= 0.9, str(r["interval"]))
        s = os.path.join(d, "c.json")
        rc2, _ = run(ex5, ["-options_file", os.path.join(out_dir, "calibrated.opts"), "-collapse_packing", os.path.join(out_dir, "packing-1.h5"),
                           "-summary", s, "-options_left_error"], check=False)
        check("calibrated.opts runs with ex5", rc2 == 0 and 0 < json.load(open(s))["repose_angle"] < 60)
    check("fit.png written", os.path.getsize(os.path.join(out_dir, "fit.png")) > 10000)
    # Another target over the same evaluations: the final profile ex5 wrote at the first point
    # (t,x,h) as the measured one. Nothing is run again; the profile's mu is the first point's.
    prof = os.path.join(out_dir, "evals", "e000", "p1", "profile.csv")
    rc, out = fit(["--profile", prof, "--vary", "contact_mu=0.1:0.9", "--base", base, "--exe", ex5,
                   "--packings", 1, "--budget", 5, "--jobs", 1, "--out", out_dir])
    r = json.load(open(os.path.join(out_dir, "fit.json")))
    check("profile of ex5: read, nothing rerun", rc in (0, 3) and r["collapses_run_now"] == 0 and len(r["target"]) == 6, out[-300:])
    check("profile of ex5: stations with heights", all(0 <= t["value"] < 0.04 for t in r["target"]), str([t["value"] for t in r["target"]]))


with tempfile.TemporaryDirectory() as tmp:
    mode = sys.argv[1]
    if mode == "fake":
        fake(tmp)
    elif mode == "fake2":
        fake2(tmp)
    elif mode == "bad":
        bad(tmp, sys.argv[2])
    else:
        real(tmp, sys.argv[2])
finish()
