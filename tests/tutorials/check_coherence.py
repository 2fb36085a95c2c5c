"""Temporal coherence of the narrow phase (-narrow_coherence, docs/contact-cost.md):
a pair side keeps the nodes that could intrude within a motion bound and
evaluates only those until the bound is exceeded. It is exact by construction,
so a deposition with it on must end in the same state, to the last digit, as
with it off -- for level-set and spherical-harmonic grains, on 1 and 2 ranks, and
with the lists' reach policy changed (-narrow_reach_*) --
while evaluating far fewer nodes."""
import json
import os
import sys
import tempfile

from reeftest import run, finish, failures, check

exe = sys.argv[1]
law = ["-contact_type", "feng", "-contact_kn", "2e4", "-contact_mu", 0.5, "-contact_damping_ratio", 0.3, "-dt", "1e-5"]
scenes = {
    "LS": ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.003,0.0025,0.002", "-shape_ls_nodes", 400,
           "-n_particles", 40, "-steps", 5000],
    "SH": ["-shape_type", "sh", "-shape_sh_from", "ellipsoid", "-shape_sh_axes", "0.003,0.0025,0.002", "-shape_sh_nodes", 300,
           "-n_particles", 24, "-steps", 3000],
}
with tempfile.TemporaryDirectory() as d:
    for name, scene in scenes.items():
        res = {}
        # The reach policy moves only the cost: wide lists of 32 steps (the former policy) end the same.
        wide = ["-narrow_reach_steps", 32, "-narrow_reach_floor", 0.01, "-narrow_reach_cap", 0.3]
        for tag, extra, np in (("off", ["-narrow_coherence", 0], 1), ("on", [], 1), ("on, 2 ranks", ["-domain_procs", "2,1,1"], 2), ("on, wide lists", wide, 1)):
            f, sj = os.path.join(d, f"{name}{len(res)}.csv"), os.path.join(d, f"{name}{len(res)}.json")
            run(exe, law + scene + extra + ["-final_state", f, "-summary", sj], np=np)
            res[tag] = (open(f).read().splitlines(), json.load(open(sj)))
        ref, off = res["off"]
        for tag in ("on", "on, 2 ranks", "on, wide lists"):
            rows, s = res[tag]
            same = len(rows) == len(ref) and all(a == b for a, b in zip(rows, ref))
            check(f"{name} coherence {tag}: final state identical to the full scan", same, f"({len(rows) - 1} grains)")
        on = res["on"][1]
        check(f"{name}: grains in contact at the end", off["contacts"] >= 10, f"({off['contacts']} contacts)")
        check(f"{name}: the full scan makes no lists", off["narrow_lists_built"] == 0 and off["narrow_lists_served"] == 0)
        # Most pair sides are served from a list, and the node evaluations drop accordingly.
        served = on["narrow_lists_served"] / max(1, on["narrow_lists_served"] + on["narrow_lists_built"])
        check(f"{name}: pair sides served from a list", served > 0.8, f"({served:.3f} of {on['narrow_lists_served'] + on['narrow_lists_built']:.0f})")
        wide_on = res["on, wide lists"][1]
        check(f"{name}: the wide lists are a different policy", wide_on["narrow_lists_built"] != on["narrow_lists_built"],
              f"({wide_on['narrow_lists_built']} against {on['narrow_lists_built']} lists made; evaluations {wide_on['narrow_evals']:.3g} against {on['narrow_evals']:.3g})")
        ratio = off["narrow_evals"] / max(1, on["narrow_evals"])
        check(f"{name}: node evaluations, full scan / coherence", ratio > 3, f"({off['narrow_evals']:.3g} / {on['narrow_evals']:.3g} = {ratio:.2f})")
finish()
