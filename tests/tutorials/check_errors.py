"""Bad input stops with a message that names the cause; -help lists the types."""
import os
import sys

from reeftest import run, check, finish

bindir = sys.argv[1]
ex2, ex3 = os.path.join(bindir, "ex2"), os.path.join(bindir, "ex3")


def fails_with(name, exe, args, *needles):
    rc, out = run(exe, args, check=False)
    ok = rc != 0 and all(n in out for n in needles)
    check(name, ok, "" if ok else f"(rc {rc}) output:\n{out[-1500:]}")


fails_with("unknown type lists the valid ones", ex2, ["-contact_type", "nosuch"], "nosuch", "-contact_type", "linear, hertz")
fails_with("unknown shape type", ex2, ["-shape_type", "cube"], "cube", "-shape_type", "sphere")
fails_with("negative dt", ex2, ["-dt", "-1e-6"], "-dt must be a positive")
fails_with("dt above the critical step", ex2, ["-dt", "1e-2"], "critical time step", "-dt_force")
fails_with("negative run length", ex3, ["-t_final", "-1", "-steps", "-1"], "-steps")
fails_with("negative sleep speed", ex3, ["-n_particles", "2", "-steps", "1", "-sleep_velocity", "-1"], "-sleep_velocity must be a speed >= 0")
fails_with("sleep after one step", ex3, ["-n_particles", "2", "-steps", "1", "-sleep_steps", "1"], "-sleep_steps 1 is out of range")
fails_with("sleep force not positive", ex3, ["-n_particles", "2", "-steps", "1", "-sleep_force", "0"], "-sleep_force must be a positive fraction")
fails_with("unreadable options file", ex2, ["-options_file", "/nonexistent/case.opts"], "/nonexistent/case.opts")
fails_with("particle outside the domain", ex2, ["-domain_lo", "1,1,1", "-domain_hi", "2,2,2"], "outside the domain", "Particle 0")
fails_with("non-finite state names step and particle", ex3, ["-n_particles", "8", "-generator_velocity", "nan,0,0", "-steps", "5"], "step 1", "not finite")
fails_with("blow-up is reported", ex2, ["-impact_speed", "500", "-max_velocity", "100"], "unstable", "-max_velocity")
fails_with("bad wall face", ex3, ["-n_particles", "8", "-wall_box_open", "top"], "top", "xmin, xmax")
# A contact deeper than the law allows says whether the step is the cause.
fails_with("grains placed overlapping: a smaller dt would not help", ex2, ["-contact_type", "feng", "-impact_target", "particle", "-impact_gap", "-0.95"],
           "overlap by", "a smaller -dt would not stop it", "placed overlapping")
# Rolling resistance (every law): the option at fault and its valid range.
for law in ("linear", "hertz", "feng"):
    L = ["-contact_type", law, "-contact_rolling_type", "constant"]
    fails_with(f"{law}: negative rolling mu", ex2, L + ["-contact_rolling_mu", "-0.1"], "-contact_rolling_mu must be a finite number >= 0", "-0.1")
    fails_with(f"{law}: NaN rolling mu", ex2, L + ["-contact_rolling_mu", "nan"], "-contact_rolling_mu must be a finite number >= 0")
fails_with("unknown rolling type", ex2, ["-contact_rolling_type", "viscous", "-contact_rolling_mu", "0.1"], "-contact_rolling_type", "viscous", "none", "constant", "epsd")
fails_with("epsd without its coefficient", ex2, ["-contact_rolling_type", "epsd"], "-contact_rolling_type epsd needs -contact_rolling_mu > 0")
fails_with("epsd stiffness negative", ex2, ["-contact_rolling_type", "epsd", "-contact_rolling_mu", "0.1", "-contact_rolling_kr", "-1"], "-contact_rolling_kr must be >= 0")
fails_with("epsd damping out of range", ex2, ["-contact_rolling_type", "epsd", "-contact_rolling_mu", "0.1", "-contact_rolling_damping", "2"], "-contact_rolling_damping must be in [0, 1]")
fails_with("epsd options with another type", ex2, ["-contact_rolling_type", "constant", "-contact_rolling_mu", "0.1", "-contact_rolling_kr", "1e-3"],
           "-contact_rolling_kr and -contact_rolling_damping belong to -contact_rolling_type epsd")
fails_with("unknown tangential stiffness form", ex2, ["-contact_type", "feng", "-contact_tangential_stiffness", "area"], "-contact_tangential_stiffness", "ratio", "pair")
rc, out = run(ex2, ["-contact_mu", "0.3", "-contact_muu", "0.1", "-options_left_error"], check=False)
check("misspelt option is reported", rc != 0 and "-contact_muu" in out and "never used" in out, out[-800:])
rc, out = run(ex2, ["-help", "-contact_type", "hertz"], check=False)
check("-help lists contact laws", "-contact_type" in out and "hertz" in out and "linear" in out, out[:500])
check("-help shows the chosen law's options with defaults", "-contact_E <" in out and "-contact_nu <" in out)
check("-help lists shapes", "-shape_type" in out and "sphere" in out)
check("-help lists integrators", "-integrator_type" in out and "verlet" in out and "euler" in out)

# Skip what a scene does not need: no wall search without walls, no
# tangential history with mu = 0 (-sim_view says so), as -log_view shows.
def event_count(out, name):
    for l in out.splitlines():
        if l.startswith(name + " "):
            return int(l.split()[1])
    return 0


_, out = run(ex2, ["-impact_target", "particle", "-contact_mu", "0", "-log_view"])
check("no wall search without walls", event_count(out, "ReefWalls") == 0, f"ReefWalls count {event_count(out, 'ReefWalls')}")
_, out = run(ex2, ["-impact_target", "wall", "-log_view"])
check("wall search with a wall", event_count(out, "ReefWalls") > 0)
_, out = run(ex3, ["-n_particles", "27", "-steps", "10", "-contact_mu", "0", "-sim_view"])
check("no tangential history with mu = 0", "tangential history not allocated" in out, out[-600:])
check("no rotation for frictionless spheres", "rotations skipped" in out)
_, out = run(ex3, ["-n_particles", "27", "-steps", "10", "-contact_mu", "0.4", "-sim_view"])
check("tangential history with friction", "tangential history kept" in out)
finish()
