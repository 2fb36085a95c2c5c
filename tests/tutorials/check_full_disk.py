"""A full disk (a 2 MB tmpfs for -output_file and -checkpoint): the run stops at the
write that fails with one error naming the file, the dataset and the cause, no HDF5
trace; the summary (on a healthy disk) is written and marked incomplete; the last
complete checkpoint and the snapshots the XDMF lists read back; no *.tmp or Open MPI
*.lock file is left, neither there nor after a kill -9 once the next run starts.
Needs root to mount the tmpfs: exits 77 (skipped) where it cannot.

usage: check_full_disk.py EX3
"""
import json
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from reeftest import ENV, check, finish, run  # noqa: E402

ex3 = sys.argv[1]
base = ["-n_particles", 1000, "-monitor_interval", 0, "-dt_quiet", "-generator_velocity", "0.3,0,-0.5"]


def leftovers(folder):
    return [f for f in os.listdir(folder) if f.endswith(".tmp") or f.endswith(".lock") or ".tmp." in f]


with tempfile.TemporaryDirectory() as d:
    full = os.path.join(d, "full")
    os.mkdir(full)
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", full], stderr=subprocess.DEVNULL).returncode != 0:
        print("skip: cannot mount a small tmpfs here (needs root)")
        sys.exit(77)
    try:
        o, ck, s = os.path.join(full, "o.h5"), os.path.join(full, "ck.h5"), os.path.join(d, "s.json")
        rc, out = run(ex3, base + ["-steps", 3000, "-output_interval", 20, "-output_file", o, "-checkpoint", ck, "-checkpoint_interval", 100, "-summary", s], check=False)
        check("full disk: the run stops with an error (not a crash)", rc == 67, f"rc {rc}\n{out[-1200:]}")
        # A write that cannot fit is refused before it starts (nothing written); one that fails
        # half-way names the dataset it was at.
        check("full disk: the error names the file, the dataset (or that nothing was written) and the cause",
              ("o.h5 (-output_file)" in out or "ck.h5.tmp (-checkpoint)" in out) and ("at dataset /" in out or "nothing was written" in out)
              and ("is full" in out or "disk full" in out), out[-1500:])
        check("full disk: no raw HDF5 trace", "HDF5-DIAG" not in out)
        summ = json.load(open(s)) if os.path.exists(s) else {}
        check("full disk: the summary on the healthy disk is written, marked incomplete", summ.get("complete") is False and "output_error" in summ and 0 < summ.get("steps", 0) < 3000,
              str(summ)[:300])
        check("full disk: no temporary or lock file left", not leftovers(full), str(leftovers(full)))
        if os.path.exists(ck):
            with h5py.File(ck, "r") as f:
                n = f["checkpoint/state"].size // 22
                st = int(np.ravel(f["checkpoint"].attrs["step"])[0])
            check("full disk: the last complete checkpoint reads back", n == 1000 and st % 100 == 0 and st <= summ.get("steps", 0), f"{n} rows, step {st}")
            fin = os.path.join(d, "fin.csv")
            rc2, out2 = run(ex3, base + ["-steps", 10, "-restart", ck, "-final_state", fin], check=False)
            check("full disk: a restart from it runs", rc2 == 0, out2[-600:])
        xmf = o[:-3] + ".xmf"
        if os.path.exists(xmf):
            listed = [g.get("Name") for g in ET.parse(xmf).getroot().iter("Grid") if g.get("Name", "").startswith("snapshot_")]
            with h5py.File(o, "r") as f:
                bad = [g for g in listed if f[g]["position"].shape != (1000, 3)]
            check(f"full disk: the {len(listed)} snapshots the XDMF lists read back", listed and not bad, str(bad[:3]))
    finally:
        subprocess.run(["umount", full])

    # kill -9 in the middle of a checkpoint: the next run writing the same files removes what it left.
    ck = os.path.join(d, "k.h5")
    for delay in (0.05, 0.2, 0.4):
        p = subprocess.Popen([ex3] + [str(a) for a in base + ["-steps", 100000, "-checkpoint", ck, "-checkpoint_interval", 1]], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             env=ENV)
        while not os.path.exists(ck) and p.poll() is None:
            time.sleep(0.005)
        time.sleep(delay)
        p.kill()
        p.wait()
    stale = leftovers(d)
    print(f"left by kill -9: {stale}")
    rc, out = run(ex3, base + ["-steps", 5, "-checkpoint", ck], check=False)
    check("kill -9: the next run removes the stale .tmp and .lock files of its outputs", rc == 0 and not leftovers(d), f"before {stale}, after {leftovers(d)}\n{out[-400:]}")
finish()
