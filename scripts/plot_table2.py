#!/usr/bin/python3
"""Table 2 over several packings, for one or more builds side by side.

usage: scripts/plot_table2.py --set LABEL DIR [DIR ...] [--set LABEL DIR ...] [-o FIG.png] [--md TABLE.md] [--title T]

Each DIR is the output folder of one `scripts/calibrate` sweep (its table.csv), one packing
each (e.g. the same sweep with -- -generator_seed 2, 3). A case missing from a folder (it
failed there) is left out of that set's mean; an angle whose fit has R^2 below --min_r2 is
shown in brackets and left out too. For every set the script prints, per
case, the repose angle of each packing, their mean and standard deviation, the mean runout
ratio and the grains, beside the paper's angle; and it draws the means with their standard
deviation against the paper's (docs/collapse.md)."""
import argparse
import csv
import os
import statistics
import sys


def read(d):
    path = os.path.join(d, "table.csv")
    if not os.path.exists(path):
        sys.exit(f"plot_table2: {path} not found (give the output folders of scripts/calibrate)")
    with open(path) as f:
        return {r["case"]: r for r in csv.DictReader(f)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--set", nargs="+", action="append", required=True, metavar=("LABEL", "DIR"))
    ap.add_argument("-o", "--output", help="figure (PNG)")
    ap.add_argument("--md", help="write the table as markdown here too")
    ap.add_argument("--title", default="Table 2 with the quick grains, three packings per case")
    ap.add_argument("--min_r2", type=float, default=0.5,
                    help="an angle whose line fit has a lower R^2 (a column that hardly moved) is shown in brackets and left out of the mean")
    a = ap.parse_args()
    sets = []
    for s in a.set:
        if len(s) < 2:
            sys.exit("plot_table2: --set needs a label and at least one folder")
        sets.append((s[0], [read(d) for d in s[1:]]))
    cases = list(sets[0][1][0].keys())
    lines = ["| case | changed | paper (deg) | " + " | ".join(f"{lab}: packings (deg) | {lab}: mean ± sd | {lab}: ΔL/L_i | {lab}: grains" for lab, _ in sets) + " |",
             "|---|---|---|" + "---|---|---|---|" * len(sets)]
    stats = {}
    for c in cases:
        row = sets[0][1][0][c]
        cells = [c, row["changed"], row["paper_repose_angle"] or "–"]
        for lab, tabs in sets:
            fits = [(float(t[c]["repose_angle"]), float(t[c]["repose_fit_r2"])) for t in tabs if c in t]
            ang = [x for x, r2 in fits if r2 >= a.min_r2] or [float("nan")]
            run = [float(t[c]["runout_ratio"]) for t in tabs if c in t]
            grains = sorted({t[c]["n_particles"] for t in tabs if c in t})
            m = statistics.mean(ang)
            sd = statistics.stdev(ang) if len(ang) > 1 else 0.0
            shown = " / ".join(f"{x:.1f}" if r2 >= a.min_r2 else f"({x:.1f}, R² {r2:.2f})" for x, r2 in fits)
            stats[(lab, c)] = (m, sd)
            cells += [shown, f"{m:.1f} ± {sd:.1f}", f"{statistics.mean(run):.2f}", ", ".join(grains)]
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines)
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text + "\n")
    if a.output:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 4.8))
        x = range(len(cases))
        w = 0.8 / (len(sets) + 1)
        paper = [float(sets[0][1][0][c]["paper_repose_angle"] or "nan") for c in cases]
        ax.bar([i - 0.4 + w / 2 for i in x], paper, w, color="0.75", label="paper (Table 2)")
        for k, (lab, _) in enumerate(sets):
            m = [stats[(lab, c)][0] for c in cases]
            sd = [stats[(lab, c)][1] for c in cases]
            ax.bar([i - 0.4 + w * (k + 1.5) for i in x], m, w, yerr=sd, capsize=3, label=f"{lab} (mean ± sd of packings)")
        ax.set_xticks(list(x))
        ax.set_xticklabels([f"{c}\n{sets[0][1][0][c]['changed']}".replace(", ", "\n") for c in cases], fontsize=7)
        ax.set_ylabel("repose angle (deg)")
        ax.legend(fontsize=8, loc="upper center", ncol=len(sets) + 1, bbox_to_anchor=(0.5, -0.22))
        ax.set_title(a.title)
        fig.tight_layout()
        fig.savefig(a.output, dpi=120)
        print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
