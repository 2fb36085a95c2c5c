"""Cost-weighted domain decomposition (-domain_balance, docs/contact-cost.md):
grains settled in a box that fills a fifth of a wide domain. Split uniformly,
one of two ranks owns them all; with the cuts at the cost quantiles the two
ranks own about as many each. The cuts do not change the result: the final
state is the same to the last digit on 1 rank and on 2 ranks with and without
balancing."""
import json
import os
import sys
import tempfile

from reeftest import run, finish, failures, check

exe = sys.argv[1]
scene = ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.003,0.0025,0.002", "-shape_ls_nodes", 200,
         "-contact_type", "feng", "-contact_kn", "2e4", "-contact_mu", 0.5, "-contact_damping_ratio", 0.3, "-dt", "1e-5",
         "-n_particles", 48, "-steps", 6000, "-wall_box_lo", "0,0,0", "-wall_box_hi", "0.04,0.03,0.1",
         "-generator_lo", "0.001,0.001,0.001", "-generator_hi", "0.039,0.029,0.05",
         "-domain_lo", "-0.01,-0.01,-0.01", "-domain_hi", "0.2,0.04,0.11"]
with tempfile.TemporaryDirectory() as d:
    res = {}
    for tag, extra, np in (("1 rank", [], 1), ("2 ranks, uniform", ["-domain_balance", 0], 2), ("2 ranks, balanced", [], 2)):
        f, sj = os.path.join(d, f"{len(res)}.csv"), os.path.join(d, f"{len(res)}.json")
        run(exe, scene + extra + ["-final_state", f, "-summary", sj], np=np)
        res[tag] = (open(f).read().splitlines(), json.load(open(sj)))
    ref = res["1 rank"][0]
    for tag in ("2 ranks, uniform", "2 ranks, balanced"):
        rows, s = res[tag]
        check(f"{tag}: final state identical to 1 rank", rows == ref, f"(ranks own {s['rank_particles']})")
    u = res["2 ranks, uniform"][1]["rank_particles"]
    b = res["2 ranks, balanced"][1]["rank_particles"]
    check("uniform split: one rank owns every grain", min(u) == 0, f"({u})")
    check("balanced split: each rank owns 40-60 % of the grains", min(b) >= 0.4 * sum(b), f"({b})")
    check("grains in contact", res["1 rank"][1]["contacts"] >= 20, f"({res['1 rank'][1]['contacts']} contacts)")
finish()
