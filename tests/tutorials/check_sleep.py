"""Sleeping grains (-sleep_velocity, docs/contact-cost.md): a grain calm for
-sleep_steps steps is frozen and the pairs of two frozen grains keep their force
instead of being recomputed. A settled pile must fall asleep, end where the same
pile without sleeping ends, give the same state on 1 and 2 ranks and after a
restart (the frozen forces live in the checkpoint), match the run that
recomputes every frozen pair, and wake when its loads change."""
import csv
import json
import os
import re
import sys
import tempfile

from reeftest import run, finish, check

# check_sleep.py EXE [SEED]: SEED pours the pile with another -generator_seed (default 1).
exe = sys.argv[1]
seed = sys.argv[2] if len(sys.argv) > 2 else 1
pile = ["-generator_seed", seed, "-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.005,0.004,0.0035", "-shape_ls_nodes", 300,
        "-contact_type", "feng", "-contact_kn", "2e5", "-contact_kt", "1e5", "-contact_mu", 0.7, "-contact_damping_ratio", 0.3,
        "-material_density", 2780, "-n_particles", 30, "-dt", "1e-5", "-wall_type", "box", "-wall_box_lo", "0,0,0",
        "-wall_box_hi", "0.04,0.04,0.2", "-generator_lo", "0.002,0.002,0.005", "-generator_hi", "0.038,0.038,0.07"]
sleep = ["-sleep_velocity", 0.002, "-sleep_steps", 1000]


def state(path):
    return {r["gid"]: r for r in csv.DictReader(open(path))}


def largest_move(a, b):
    return max(max(abs(float(a[g][k]) - float(b[g][k])) for k in ("x", "y", "z")) for g in a)


with tempfile.TemporaryDirectory() as d:
    p = lambda n: os.path.join(d, n)
    runs = {
        "awake": (pile + ["-t_final", 0.9], 1),
        "asleep": (pile + sleep + ["-t_final", 0.9, "-monitor_interval", 2500], 1),
        "asleep, 2 ranks": (pile + sleep + ["-t_final", 0.9, "-domain_procs", "2,1,1"], 2),
        "asleep, recomputed": (pile + sleep + ["-t_final", 0.9, "-sleep_cache", 0], 1),
    }
    out, log = {}, {}
    for k, (name, (args, np)) in enumerate(runs.items()):
        log[name] = run(exe, args + ["-final_state", p(f"{k}.csv"), "-summary", p(f"{k}.json")], np=np)[1]
        out[name] = (state(p(f"{k}.csv")), json.load(open(p(f"{k}.json"))), open(p(f"{k}.csv")).read())
    # The restart: a checkpoint at the first progress line where some grains sleep and
    # some do not (when that is depends on the pour, so it is read from the run itself).
    n = out["asleep"][1]["n_particles"]
    prog = [(float(t), int(a)) for t, a in re.findall(r"t (\S+) s .* asleep (\d+)", log["asleep"])]
    t_half = next((t for t, a in prog if 0 < a < n), 0.45)
    run(exe, pile + sleep + ["-t_final", f"{t_half:.6g}", "-checkpoint", p("half.h5"), "-summary", p("half.json")])
    half = json.load(open(p("half.json")))
    run(exe, pile + sleep + ["-t_final", 0.9, "-restart", p("half.h5"), "-final_state", p("r.csv"), "-summary", p("r.json")])

    st, s, text = out["asleep"]
    check("the settled pile falls asleep", s["asleep"] >= 0.9 * n, f"({s['asleep']} of {n} asleep at 0.9 s)")
    # A grain still rocking on its curved side keeps ~1e-8 J (docs/contact.md); asleep it has none.
    check("the pile is still: kinetic energy under 1e-12 J", s["final_kinetic_energy"] < 1e-12, f"(KE {s['final_kinetic_energy']:.3g} J)")
    check("frozen pairs were not recomputed", s["sleep_pairs_skipped"] > 1e4, f"({s['sleep_pairs_skipped']:.0f} pair evaluations saved)")
    check("grains in contact (the comparison means something)", s["contacts"] >= 30, f"({s['contacts']} contacts)")
    aw = out["awake"]
    # Both runs are the same bits until the first grain sleeps; from then on a stopped
    # grain that would have crept, or a pile that wakes and settles again, moves the
    # end. Over pours of seeds 1-9 the largest difference was 1e-9 to 4.1e-5 m
    # (docs/contact-cost.md): within 1e-4 m, 1.2 % of the grains' 8.2 mm size.
    move = largest_move(st, aw[0])
    check("the pile ends where the awake pile ends", move < 1e-4, f"(largest difference {move:.3g} m; packing height {s['packing_height']:.6f} against {aw[1]['packing_height']:.6f} m)")
    check("the awake run has nobody asleep", aw[1]["asleep"] == 0 and aw[1]["sleep_pairs_skipped"] == 0)
    same = out["asleep, 2 ranks"][2] == text
    check("2 ranks: final state identical to 1 rank", same)
    same = open(p("r.csv")).read() == text
    check("restart from the checkpoint: final state identical to the straight run", same, f"({half['asleep']} asleep at the checkpoint)")
    check("the checkpoint was taken with some grains asleep", 0 < half["asleep"] < n, f"({half['asleep']} of {n} at {t_half:g} s)")
    rc = largest_move(st, out["asleep, recomputed"][0])
    check("the kept forces are the recomputed ones (to round-off)", rc < 1e-12, f"(largest difference {rc:.3g} m)")
    # Wake: gravity turned by 0.1 rad changes every grain's net force by 0.1 m g, ten times the
    # wake threshold (2 x 1 %), so the whole pile wakes at the first step and moves.
    run(exe, pile + sleep + ["-t_final", 0.9, "-checkpoint", p("end.h5")])
    run(exe, pile + sleep + ["-t_final", 0.9001, "-restart", p("end.h5"), "-restart_allow", "gravity", "-gravity", "0.9793,0,-9.761",
                             "-summary", p("w.json")])
    w = json.load(open(p("w.json")))
    check("a changed load wakes the pile", w["asleep"] <= 0.1 * n and w["final_kinetic_energy"] > 0, f"({w['asleep']} asleep 10 steps later, KE {w['final_kinetic_energy']:.3g} J)")
finish()
