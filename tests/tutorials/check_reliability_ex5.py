"""Reliability of the column collapse (ex5) with its own files: every output path is
checked before the fill; a fill in progress moves with its files and continues only
under the options it was started with; a signal in the fill says what the next run
continues from (docs/validation.md, "Bad input and faults").

usage: check_reliability_ex5.py EX5
"""
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import ENV, TINY_COLLAPSE, check, finish, run  # noqa: E402

ex5 = sys.argv[1]
SCENE = TINY_COLLAPSE  # the scene of ex5_tiny_collapse


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest() if os.path.exists(path) else None


def refused(name, args, *needles, untouched=(), absent=()):
    before = {p: digest(p) for p in untouched}
    rc, out = run(ex5, SCENE + args, check=False)
    changed = [p for p in untouched if digest(p) != before[p]]
    made = [p for p in absent if os.path.exists(p)]
    ok = rc != 0 and all(n in out for n in needles) and "fill: pack" not in out and not changed and not made
    check(name, ok, "" if ok else f"(rc {rc}, changed {changed}, made {made}) output:\n{out[-1500:]}")


with tempfile.TemporaryDirectory() as d:
    P = lambda f: os.path.join(d, f)  # noqa: E731
    x = P("x.h5")
    # N2: every output of ex5 is checked before the fill.
    for opt, val in (("-collapse_profile", "nodir/p.csv"), ("-collapse_speed", "nodir/s.csv"), ("-collapse_plot", "nodir/pre"), ("-summary", "nodir/s.json")):
        refused(f"N2: {opt} in a missing folder fails before the fill", ["-collapse_packing", x, opt, P(val), "-summary" if opt != "-summary" else "-output_file", P("s.json" if opt != "-summary" else "o.h5")],
                opt, "nodir", "does not exist", absent=[x, x + ".fill.json"])
    refused("N2: -collapse_packing in a missing folder", ["-collapse_packing", P("nodir/x.h5")], "-collapse_packing", "does not exist")
    refused("N2: -collapse_profile and -collapse_speed one file", ["-collapse_profile", P("p.csv"), "-collapse_speed", P("p.csv")], "-collapse_profile", "-collapse_speed", "same file")
    refused("N2: -collapse_plot files over -collapse_profile", ["-collapse_profile", P("pl_profile.csv"), "-collapse_plot", P("pl")], "-collapse_plot", "pl_profile.csv")

    # N8: a fill stopped by -collapse_wall_limit continues after its files were moved.
    r = P("R.h5")
    rc, out = run(ex5, SCENE + ["-collapse_packing", r, "-collapse_wall_limit", 0, "-summary", P("r1.json")], check=False)
    state = json.load(open(r + ".fill.json")) if os.path.exists(r + ".fill.json") else {}
    check("N8: the fill stopped after its first pack, state kept", rc == 0 and state.get("packs") == 1, out[-600:])
    check("N8: the fill state names its checkpoint relative to itself", state.get("checkpoint") == "R.h5.fill-1.h5", str(state.get("checkpoint")))
    moved = P("moved")
    os.mkdir(moved)
    for f in ("R.h5.fill.json", "R.h5.fill-1.h5"):
        shutil.move(P(f), os.path.join(moved, f))
    r2 = os.path.join(moved, "R.h5")

    # N9: the fill continues only under its own fill options (checked before any pack).
    for opt, val, was in (("-collapse_pack", 30, "60"), ("-collapse_fill_speed", 0.1, "0.05"), ("-generator_seed", 7, "1"), ("-collapse_fill_interval", 0.5, "1")):
        refused(f"N9: a resume with another {opt} is refused", ["-collapse_packing", r2, opt, val], opt, f"started with {opt} {was}", f"this run gives {val}",
                untouched=[r2 + ".fill.json", r2 + ".fill-1.h5"], absent=[r2])

    rc, out = run(ex5, SCENE + ["-collapse_packing", r2, "-collapse_wall_limit", 0, "-summary", P("r2.json")], check=False)
    state = json.load(open(r2 + ".fill.json")) if os.path.exists(r2 + ".fill.json") else {}
    check("N8: the moved fill continues (pack 2)", rc == 0 and "fill: continuing from " + os.path.join(moved, "R.h5.fill-1.h5") in out and state.get("packs") == 2, out[-800:])
    os.remove(os.path.join(moved, "R.h5.fill-2.h5"))
    refused("N8: a fill state whose checkpoint is gone names it", ["-collapse_packing", r2], "R.h5.fill-2.h5", "not there", "delete", untouched=[r2 + ".fill.json"])

    # N14 (ex5): a signal in the fill says what the next run continues from, and nothing contrary.
    t = P("T.h5")
    p = subprocess.Popen([ex5] + [str(a) for a in SCENE + ["-collapse_packing", t]], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)
    seen = ""
    for line in p.stdout:
        seen += line
        if line.startswith("fill: pack 2 "):
            break
    p.send_signal(signal.SIGTERM)
    seen += p.stdout.read()
    rc = p.wait(timeout=120)
    check("N14: SIGTERM in the fill names the fill state to continue from", rc == 143 and "continues the fill from " + t + ".fill.json" in seen, f"rc {rc}\n{seen[-600:]}")
    check("N14: and does not say there is nothing to restart from", "nothing to restart from" not in seen, seen[-600:])
finish()
