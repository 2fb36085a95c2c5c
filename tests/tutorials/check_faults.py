"""Faults: SIGTERM/SIGINT mid-run finish the step, write the checkpoint and a
summary marked incomplete, and exit non-zero; the restart from that checkpoint
ends bit for bit where the straight run ends; kill -9 during the writes leaves
the previous checkpoint and the listed snapshots valid; a restart appends to
the snapshot series and its XDMF sidecar."""
import csv
import ctypes
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np

from reeftest import ENV, run, check, close, finish

exe = sys.argv[1]
base = ["-n_particles", 125, "-monitor_interval", 200, "-dt_quiet", "-generator_velocity", "0.3,0,-0.5"]
T = 0.03  # 3,000 steps of 1e-5 s


def rows(path):
    with open(path) as f:
        return [r for r in csv.reader(f)]


def start(args):
    return subprocess.Popen([exe] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)


def wait_for_step(p, at_least):
    """Reads monitor lines until the run reports a step >= at_least; returns what it read."""
    seen = []
    for line in p.stdout:
        seen.append(line)
        w = line.split()
        if len(w) > 1 and w[0] == "step" and w[1].isdigit() and int(w[1]) >= at_least:
            break
    return seen


with tempfile.TemporaryDirectory() as d:
    straight = os.path.join(d, "straight.csv")
    run(exe, base + ["-t_final", T, "-final_state", straight])

    for sig, name in ((signal.SIGTERM, "SIGTERM"), (signal.SIGINT, "SIGINT")):
        ck, s, part, fin = (os.path.join(d, f"{name}.{e}") for e in ("h5", "json", "csv", "final.csv"))
        p = start(base + ["-t_final", T, "-checkpoint", ck, "-summary", s, "-final_state", part])
        wait_for_step(p, 600)
        p.send_signal(sig)
        out = p.stdout.read()
        rc = p.wait()
        check(f"{name}: exit code 128 + {int(sig)}", rc == 128 + int(sig), f"rc {rc}\n{out[-800:]}")
        check(f"{name}: the run says why it stopped", f"Signal {int(sig)}: stopped after step" in out and "incomplete" in out, out[-600:])
        summ = json.load(open(s)) if os.path.exists(s) else {}
        check(f"{name}: summary written and marked incomplete", summ.get("complete") is False and summ.get("stopped_by_signal") == int(sig), str(summ)[:300])
        stopped = summ.get("steps", 0)
        check(f"{name}: stopped mid-run", 600 <= stopped < 3000, f"at step {stopped}")
        with h5py.File(ck, "r") as f:
            check(f"{name}: checkpoint at the step the run stopped", int(np.ravel(f["checkpoint"].attrs["step"])[0]) == stopped)
        rc, out = run(exe, base + ["-t_final", T, "-restart", ck, "-final_state", fin], check=False)
        check(f"{name}: restart runs to the end", rc == 0, out[-800:])
        a, b = rows(straight), rows(fin)
        check(f"{name}: restart = straight run, bit for bit (every digit of every particle)", a == b, f"{len(a)} vs {len(b)} rows")

    # kill -9 while writing a checkpoint and a snapshot every step: what is on disk stays valid.
    T2, straight2 = 0.2, os.path.join(d, "straight2.csv")
    run(exe, base + ["-t_final", T2, "-final_state", straight2, "-monitor_interval", 0])
    for delay in (0.0, 0.05, 0.3):
        ck, h5 = os.path.join(d, f"k{delay}.h5"), os.path.join(d, f"snap{delay}.h5")
        xmf = h5[:-3] + ".xmf"
        p = start(base + ["-t_final", T2, "-checkpoint", ck, "-checkpoint_interval", 1, "-output_interval", 1, "-output_file", h5, "-monitor_interval", 0])
        while not os.path.exists(ck) and p.poll() is None:  # the first checkpoint is on disk: writes go on every step
            time.sleep(0.005)
        time.sleep(delay)
        p.kill()
        p.wait()
        check(f"kill -9 {delay} s after the first checkpoint: killed mid-run", p.returncode == -9, f"rc {p.returncode}")
        ok_ck = os.path.exists(ck)
        if ok_ck:
            with h5py.File(ck, "r") as f:
                ok_ck = f["checkpoint/state"].shape[0] == 125 * 22 or f["checkpoint/state"].shape == (125, 22) or f["checkpoint/state"].size == 125 * 22
        check(f"kill -9 after {delay} s: the last checkpoint reads back whole", ok_ck)
        if os.path.exists(xmf):
            listed = [g.get("Name") for g in ET.parse(xmf).getroot().iter("Grid") if g.get("Name", "").startswith("snapshot_")]
            with h5py.File(h5, "r") as f:
                bad = [g for g in listed if f[g]["position"].shape != (125, 3) or not np.all(np.isfinite(f[g]["position"][()]))]
            check(f"kill -9 after {delay} s: every snapshot the XDMF lists ({len(listed)}) reads back", listed and not bad, str(bad[:3]))
        fin = os.path.join(d, f"k{delay}.csv")
        rc, out = run(exe, base + ["-t_final", T2, "-restart", ck, "-final_state", fin, "-monitor_interval", 0], check=False)
        check(f"kill -9 after {delay} s: restart from it = straight run, bit for bit", rc == 0 and rows(fin) == rows(straight2), out[-500:])

    # A restart appends to the snapshot series (and drops snapshots written after the checkpoint).
    h5, ck = os.path.join(d, "series.h5"), os.path.join(d, "series_ck.h5")
    common = base + ["-monitor_interval", 0, "-output_interval", 100, "-output_file", h5]
    run(exe, common + ["-steps", 400, "-checkpoint", ck])
    run(exe, common + ["-steps", 400, "-restart", ck])
    with h5py.File(h5, "r") as f:
        groups = sorted(k for k in f.keys() if k.startswith("snapshot_"))
        steps = [int(np.ravel(f[g].attrs["step"])[0]) for g in groups]
        times = [float(np.ravel(f[g].attrs["time"])[0]) for g in groups]
    check("restart appends: snapshots 0..800 every 100 steps", steps == list(range(0, 900, 100)), str(steps))
    check("snapshot times increase", all(b > a for a, b in zip(times, times[1:])))
    listed = [g.get("Name") for g in ET.parse(h5[:-3] + ".xmf").getroot().iter("Grid") if g.get("Name", "").startswith("snapshot_")]
    check("XDMF series is continuous over the restart", listed == groups, str(listed))
    # A restart from step 400 of a file that went on to 800 drops 500..800 before appending.
    run(exe, common + ["-steps", 100, "-restart", ck])
    with h5py.File(h5, "r") as f:
        steps = sorted(int(np.ravel(f[g].attrs["step"])[0]) for g in f.keys() if g.startswith("snapshot_"))
    check("restart drops the snapshots after its checkpoint", steps == [0, 100, 200, 300, 400, 500], str(steps))

    # A run killed inside an MPI-IO file open can leave Open MPI's shared-file-pointer
    # semaphore for that file name locked in /dev/shm (sharedfp/sm); a later run writing a
    # file of the same name must not wait on it for ever (ReefDEM leaves that component out).
    name = f"stale{os.getpid()}.h5"
    libc = ctypes.CDLL("libc.so.6")
    libc.sem_open.restype = ctypes.c_void_p
    sem = libc.sem_open(f"/OMPIO_{name}".encode(), os.O_CREAT, 0o600, 0)  # created locked
    try:
        p = subprocess.run([exe] + [str(a) for a in base + ["-steps", 2, "-output_interval", 1, "-output_file", os.path.join(d, name), "-monitor_interval", 0]],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV, timeout=120)
        ok = p.returncode == 0
    except subprocess.TimeoutExpired:
        ok = False
    finally:
        libc.sem_unlink(f"/OMPIO_{name}".encode())
    check("a stale shared-file-pointer semaphore of the same file name does not hang the run", sem is not None and ok)
finish()
