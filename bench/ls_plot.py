"""Plots time per contact against node count from bench_ls -csv output.
Usage: /usr/bin/python3 bench/ls_plot.py ls_cost.csv docs/figures/ls_cost.png"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

src, out = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(src)))
fig, ax = plt.subplots(figsize=(6, 4.2))
ell = sorted((int(r["nodes"]), float(r["us_per_contact"]), int(r["cells"])) for r in rows if r["series"] == "ellipsoid" and r["cells"] == "24")
ax.plot([e[0] for e in ell], [e[1] for e in ell], "o-", label="ellipsoid pair, 24 cells")
for r in rows:
    if r["series"] == "ellipsoid" and r["cells"] != "24":
        ax.plot(int(r["nodes"]), float(r["us_per_contact"]), "s", color="grey", ms=5)
        ax.annotate(f"{r['cells']} cells", (int(r["nodes"]), float(r["us_per_contact"])), textcoords="offset points", xytext=(6, -3), fontsize=7, color="grey")
marks = {"all": "^", "open": "o", "none": "v"}
for m, mk in marks.items():
    p = sorted((int(r["nodes"]), float(r["us_per_contact"])) for r in rows if r["series"] == "porous" and r["void_nodes"] == m)
    if p:
        ax.plot([q[0] for q in p], [q[1] for q in p], mk + "--", label=f"porous grain, -shape_ls_void_nodes {m}")
if ell:
    n0, t0 = ell[0][0], ell[0][1]
    xs = [n0, ell[-1][0]]
    ax.plot(xs, [t0 * (x / n0) for x in xs], ":", color="k", lw=0.8, label="proportional to N")
    ax.plot(xs, [t0 * (x / n0) ** 0.5 for x in xs], "-.", color="k", lw=0.8, label="proportional to sqrt(N)")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("surface nodes per particle N")
ax.set_ylabel("time per contact (us, thread CPU)")
ax.set_title("Level-set narrow phase + feng, 3 % overlap")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(out, dpi=130)
print("wrote", out)
