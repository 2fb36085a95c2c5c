"""Helpers for the tutorial tests: run an executable, read its -summary JSON."""
import json
import os
import subprocess
import sys
import tempfile

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OMPI_MCA_btl_vader_single_copy_mechanism="none")

# The tiny column collapse of ex5 (check_collapse.py, check_reliability_ex5.py): 3 mm spheres
# in a 30 x 15 x 30 mm column (aspect ratio a = 1), linear springs soft enough for
# dt = 4e-5 s (0.27 of the critical step), friction 0.5.
TINY_COLLAPSE = ["-collapse_length", 0.03, "-collapse_depth", 0.015, "-collapse_height", 0.03, "-collapse_runout", 0.09,
                 "-shape_type", "sphere", "-shape_sphere_radius", 0.0015, "-material_density", 2780,
                 "-contact_type", "linear", "-contact_kn", 2000, "-contact_mu", 0.5, "-contact_damping_ratio", 0.3,
                 "-integrator_local_damping", 0.3, "-dt", 4e-5, "-collapse_relax", 0.2, "-collapse_time", 1.5,
                 "-collapse_pack", 60, "-collapse_profile_times", "0,0.2"]


def run(exe, args, np=1, check=True, mpiexec="mpiexec"):
    """Runs exe with args (list); returns (returncode, stdout+stderr)."""
    cmd = ([mpiexec, "-n", str(np)] if np > 1 else []) + [exe] + [str(a) for a in args]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV, timeout=600)
    if check and p.returncode != 0:
        sys.stderr.write(p.stdout)
        raise SystemExit(f"command failed ({p.returncode}): {' '.join(cmd)}")
    return p.returncode, p.stdout


def summary(exe, args, np=1):
    """Runs exe with -summary into a temporary file and returns the parsed JSON."""
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "s.json")
        run(exe, list(args) + ["-summary", path, "-options_left_error"], np=np)
        with open(path) as f:
            return json.load(f)


failures = []


def close(name, got, want, rtol=None, atol=None):
    """Records a failure unless got is within rtol (relative) or atol of want."""
    err = abs(got - want)
    ok = (rtol is not None and err <= rtol * abs(want)) or (atol is not None and err <= atol)
    print(f"{'ok  ' if ok else 'FAIL'} {name}: got {got:.8g}, expected {want:.8g}"
          + (f" (rtol {rtol})" if rtol is not None else "") + (f" (atol {atol})" if atol is not None else ""))
    if not ok:
        failures.append(name)


def check(name, cond, detail=""):
    print(f"{'ok  ' if cond else 'FAIL'} {name} {detail}")
    if not cond:
        failures.append(name)


def finish():
    if failures:
        raise SystemExit(f"{len(failures)} check(s) failed: {', '.join(failures)}")
    print("all checks passed")
