#!/usr/bin/python3
"""Volume and surface area of SH fits against degree (the paper's Fig. 10 study).

Usage: scripts/plot_sh_fig10.py STUDY.csv OUT.png [TABLE.md]
STUDY.csv comes from `bench_sh -mode study`; TABLE.md receives a markdown table."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

src, out = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(src)))
cases = []
for r in rows:
    key = (r["particle"], r["stretch"])
    if key not in cases:
        cases.append(key)
fig, axs = plt.subplots(2, len(cases), figsize=(4.2 * len(cases), 6.5), squeeze=False)
for j, (p, st) in enumerate(cases):
    rs = [r for r in rows if (r["particle"], r["stretch"]) == (p, st)]
    n = [int(r["degree"]) for r in rs]
    for i, (q, label) in enumerate((("volume", "volume"), ("area", "surface area"))):
        ax = axs[i][j]
        ax.plot(n, [float(r[q]) for r in rs], "o-", ms=3, label="SH fit")
        ax.axhline(float(rs[0][q + "_ref"]), color="k", ls="--", lw=1, label="reference")
        ax.set_xlabel("SH degree N")
        ax.set_ylabel(label)
        ax.set_title(f"{p}{' (stretched)' if st == 'yes' else ''}")
        ax.set_xticks(range(0, 21, 5))
        ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=120)
if len(sys.argv) > 3:
    with open(sys.argv[3], "w") as f:
        f.write("| N | " + " | ".join(f"{p}{' stretched' if s == 'yes' else ''}: V err, A err, surface rms" for p, s in cases) + " |\n")
        f.write("|---|" + "---|" * len(cases) + "\n")
        for N in range(1, 21):
            cells = []
            for c in cases:
                r = [x for x in rows if (x["particle"], x["stretch"]) == c and int(x["degree"]) == N][0]
                cells.append(f"{float(r['volume_err']):+.2e}, {float(r['area_err']):+.2e}, {float(r['surface_rms']):.1e}")
            f.write(f"| {N} | " + " | ".join(cells) + " |\n")
