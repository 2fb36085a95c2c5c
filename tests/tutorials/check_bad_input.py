"""Bad input of every kind (options, output paths, integers, run length, skin,
shapes without contact nodes, checkpoints of another scene) stops at set-up
with a non-zero exit and a message that names the input, and leaves no output
file that looks valid."""
import json
import os
import sys
import tempfile

import numpy as np

from reeftest import run, check, finish

bindir = sys.argv[1]
ex2, ex3 = os.path.join(bindir, "ex2"), os.path.join(bindir, "ex3")
small = ["-n_particles", 27, "-monitor_interval", 0, "-dt_quiet"]


def fails_with(name, exe, args, *needles, absent=(), ran=False):
    """Non-zero exit, every needle in the output, no file of `absent` left behind;
    the timeout of run() (600 s) catches a hang, and the step count proves no run."""
    rc, out = run(exe, args, check=False)
    left = [p for p in absent if os.path.exists(p)]
    ok = rc != 0 and all(n in out for n in needles) and not left and (ran or "deposited" not in out)
    check(name, ok, "" if ok else f"(rc {rc}, left {left}) output:\n{out[-1500:]}")
    return out


with tempfile.TemporaryDirectory() as d:
    s = os.path.join(d, "s.json")
    # 1. Output paths are checked before the run, not after it.
    for opt in ("-summary", "-final_state", "-checkpoint", "-output_file"):
        fails_with(f"{opt} in a missing folder fails at start", ex3, ["-steps", 20000, opt, "/nonexistent/dir/f"], opt, "/nonexistent/dir", "does not exist")
    fails_with("-summary naming a folder", ex3, small + ["-steps", 5, "-summary", d], "-summary", "folder")
    ro = os.path.join(d, "ro")
    os.mkdir(ro)
    os.chmod(ro, 0o500)
    if os.access(ro, os.W_OK):  # root ignores permissions: nothing to test
        print("skip read-only folder check (running as root)")
    else:
        fails_with("read-only folder", ex3, small + ["-steps", 5, "-summary", os.path.join(ro, "s.json")], "not writable")

    # 2. Integers out of PetscInt range are refused, not wrapped.
    fails_with("-steps 2^32+1", ex3, small + ["-steps", 4294967297], "-steps", "4294967297", "out of range")
    fails_with("-steps 2^63-1", ex3, small + ["-steps", 9223372036854775807], "-steps", "9223372036854775807", "out of range")
    fails_with("-n_particles 2^32+1", ex3, ["-n_particles", 4294967297, "-steps", 1], "-n_particles", "4294967297", "out of range")
    fails_with("negative -steps", ex3, small + ["-steps", -3], "-steps", "-3")

    # 3. Run length.
    fails_with("-t_final inf", ex3, small + ["-t_final", "inf"], "-t_final", "finite")
    rc, out = run(ex3, small + ["-steps", 1000000000, "-t_final", 0.0005, "-summary", s])
    steps = json.load(open(s))["steps"]
    check("-steps and -t_final: the first reached ends the run", rc == 0 and steps == 50 and "the first reached ends the run" in out, f"steps {steps}")

    # 4. Neighbour skin.
    fails_with("-skin_factor -1", ex3, small + ["-steps", 5, "-skin_factor", -1], "-skin_factor", "-1")
    fails_with("-skin nan", ex3, small + ["-steps", 5, "-skin", "nan"], "-skin", "nan")
    fails_with("-skin -1", ex3, small + ["-steps", 5, "-skin", -1], "-skin", "-1")

    # 5. Grains without contact nodes.
    fails_with("LS shape with no nodes", ex2, ["-shape_type", "ls", "-shape_ls_from", "sphere", "-shape_ls_nodes", 0, "-contact_type", "feng", "-contact_kn", 1e5],
               "no surface nodes", "-shape_ls_nodes")
    fails_with("SH shape with no nodes", ex2, ["-shape_type", "sh", "-shape_sh_from", "sphere", "-shape_sh_nodes", 0, "-contact_type", "feng", "-contact_kn", 1e5],
               "no surface nodes", "-shape_sh_nodes")

    # 13. Smaller ones.
    for opt in ("-output_interval", "-monitor_interval", "-checkpoint_interval"):
        fails_with(f"negative {opt}", ex3, small + ["-steps", 5, opt, -10], opt, "-10")
    fails_with("-max_velocity nan", ex3, small + ["-steps", 5, "-max_velocity", "nan"], "-max_velocity", "nan")
    fails_with("-narrow_reach_steps 0", ex3, small + ["-steps", 5, "-narrow_reach_steps", 0], "-narrow_reach_steps", "positive")
    fails_with("-narrow_reach_floor above the cap", ex3, small + ["-steps", 5, "-narrow_reach_floor", 0.2, "-narrow_reach_cap", 0.1], "-narrow_reach_floor", "0.2", "0.1",
               "floor <= cap")
    h5 = os.path.join(d, "bad.h5")
    fails_with("unknown -output_fields name leaves no snapshot file", ex3, small + ["-steps", 5, "-output_interval", 1, "-output_file", h5, "-output_fields", "velocity,speed"],
               "-output_fields", "speed", "velocity, omega", absent=[h5, os.path.join(d, "bad.xmf")])
    fails_with("-options_left_error writes no summary", ex3, small + ["-steps", 5, "-summary", s + "2", "-contact_muu", 0.1, "-options_left_error"], "-contact_muu", "never used",
               absent=[s + "2"], ran=True)

    # 7. A checkpoint knows its scene.
    ck = os.path.join(d, "ck.h5")
    run(ex3, small + ["-steps", 200, "-checkpoint", ck])
    fails_with("restart with another sphere radius", ex3, small + ["-steps", 10, "-restart", ck, "-shape_sphere_radius", 0.0021, "-summary", s + "3"], "shapes differ",
               "-restart_allow shapes", absent=[s + "3"])
    fails_with("restart with another particle count", ex3, small + ["-n_particles", 30, "-steps", 10, "-restart", ck], "holds 27 particles", "set up 30", "-restart_allow particles")
    fails_with("restart with another contact law", ex3, small + ["-steps", 10, "-restart", ck, "-contact_type", "linear", "-contact_kn", 1e4], "law differ", "-restart_allow law")
    fails_with("restart with another mu", ex3, small + ["-steps", 10, "-restart", ck, "-contact_mu", 0.3], "law differ", "mu 0.5", "mu 0.3")
    fails_with("restart with other walls", ex3, small + ["-steps", 10, "-restart", ck, "-wall_box_hi", "0.1,0.1,0.2"], "walls differ", "-restart_allow walls")
    fails_with("restart with another density", ex3, small + ["-steps", 10, "-restart", ck, "-material_density", 2600], "material differ")
    fails_with("restart with other gravity", ex3, small + ["-steps", 10, "-restart", ck, "-gravity", "0,0,-1"], "gravity differ")
    fails_with("unknown -restart_allow part", ex3, small + ["-steps", 10, "-restart", ck, "-restart_allow", "colour"], "colour", "law, material")
    fails_with("restart past -t_final", ex3, small + ["-restart", ck, "-t_final", 0.001], "past -t_final", "t = 0.002")
    # Deliberate changes pass with -restart_allow and act: a new mu is used from the restart on.
    rc, out = run(ex3, small + ["-steps", 10, "-restart", ck, "-contact_mu", 0.3, "-restart_allow", "law", "-sim_view"], check=False)
    check("-restart_allow law takes a new mu", rc == 0 and "mu 0.3" in out, out[-800:])
    rc, out = run(ex3, small + ["-steps", 10, "-restart", ck, "-wall_box_hi", "0.1,0.1,0.2", "-restart_allow", "walls,law"], check=False)
    check("-restart_allow walls takes new walls", rc == 0, out[-800:])
    # A damaged checkpoint is refused by name.
    bad = os.path.join(d, "bad_ck.h5")
    with open(bad, "wb") as f:
        f.write(b"not an HDF5 file" * 64)
    fails_with("restart from a file that is not a checkpoint", ex3, small + ["-steps", 10, "-restart", bad], "bad_ck.h5")
    fails_with("restart from a missing file", ex3, small + ["-steps", 10, "-restart", os.path.join(d, "none.h5")], "none.h5")
finish()
