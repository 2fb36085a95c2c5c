"""Level-set grains under feng with friction and the wrench-rate dashpot
(docs/contact.md): the dashpot keeps each pair's last elastic wrench in the
contact history, so that state must travel with migrating pairs and live in
checkpoints. A deposition on 1 and 2 ranks, and the same run stopped at half
time and restarted, must give the same final state to the last digit.
With "epsd" (argv[2]) the pairs also carry the rolling spring of
-contact_rolling_type epsd, and with "epsd_spheres" the same for the sphere
shape under linear on the fused kernel: that history must travel and restart alike."""
import json
import os
import sys
import tempfile

from reeftest import run, finish, failures, check

exe = sys.argv[1]
variant = sys.argv[2] if len(sys.argv) > 2 else "dashpot"
common = ["-shape_type", "ls", "-shape_ls_from", "ellipsoid", "-shape_ls_axes", "0.003,0.0025,0.002", "-shape_ls_nodes", 300,
          "-contact_type", "feng", "-contact_kn", "2e4", "-contact_mu", 0.5, "-contact_damping_ratio", 0.3,
          "-n_particles", 40, "-dt", "1e-5"]
if variant.startswith("epsd"):
    common += ["-contact_rolling_type", "epsd", "-contact_rolling_mu", 0.1, "-contact_rolling_damping", 0.3]
if variant == "epsd_spheres":  # linear: the fused sphere kernel keeps the rolling springs
    common = ["-shape_type", "sphere", "-shape_sphere_radius", 0.0025] + common[8:]
    common[common.index("feng")] = "linear"
with tempfile.TemporaryDirectory() as d:
    f1, f2, f3, ck = (os.path.join(d, n) for n in ("one.csv", "two.csv", "restart.csv", "half.h5"))
    sj = os.path.join(d, "one.json")
    run(exe, common + ["-steps", 4000, "-final_state", f1, "-summary", sj])
    contacts = json.load(open(sj))["contacts"]
    run(exe, common + ["-steps", 4000, "-final_state", f2, "-domain_procs", "2,1,1"], np=2)
    run(exe, common + ["-steps", 2000, "-checkpoint", ck])
    run(exe, common + ["-steps", 2000, "-restart", ck, "-final_state", f3])
    rows = [open(f).read().splitlines() for f in (f1, f2, f3)]
    for name, r in (("2 ranks", rows[1]), ("restart at step 2000", rows[2])):
        same = len(r) == len(rows[0]) and all(a == b for a, b in zip(r, rows[0]))
        print(f"{'ok  ' if same else 'FAIL'} {name}: {len(r) - 1} grains, final state identical to the 1-rank straight run: {same}")
        if not same:
            failures.append(name)
    # The comparison means something only if the grains touched (springs and dashpot state in play).
    check("grains in contact at the end", contacts >= 20, f"({contacts} contacts)")
finish()
