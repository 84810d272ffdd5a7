#!/usr/bin/python3
"""Plot of `fedem size-scatter`: DIR/summary.json and DIR/size_scatter_samples.csv ->
DIR/size_scatter.png.

    plot_size_scatter.py DIR

Left: the scatter of one RVE's stress response against the grains per RVE (log-log, with
its standard error, the fitted power law and the slope -1/2 of independent grains through
the largest size). Middle: the scatter at each level of the path, one line per size.
Right: q/p of every sample along the path, one colour per size.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv  # noqa: E402


def main(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    rows = s["rows"]
    increment = s["settings"]["increment"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    ax = axes[0]
    good = [r for r in rows if r["scatter"] is not None]
    n = [r["grains"] for r in good]
    ax.errorbar(n, [r["scatter"] for r in good],
                yerr=[r["scatter_standard_error"] or 0 for r in good],
                fmt="o-", capsize=3, label="measured")
    for r in good:
        if r["failed"]:
            ax.annotate(f"{r['failed']} failed", (r["grains"], r["scatter"]),
                        textcoords="offset points", xytext=(4, 4), fontsize=8, color="red")
    b = s.get("scaling_exponent")
    if good and b is not None:
        last = good[-1]
        xs = [min(n), max(n)]
        ax.plot(xs, [last["scatter"] * (x / last["grains"]) ** -0.5 for x in xs], "k:",
                label="slope -1/2 (independent grains)")
        a = good[0]["scatter"] * good[0]["grains"] ** b
        ax.plot(xs, [a * x ** -b for x in xs], "C1--", lw=0.8,
                label=f"fit: scatter ~ grains^{-b:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("grains per RVE")
    ax.set_ylabel("scatter of the stress response [-]")
    ax.set_title("scatter of one RVE's response")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)

    axial = [100. * abs(increment[1]) * (k + 1) for k in range(s["settings"]["levels"])]
    ax = axes[1]
    for r in rows:
        ls = r["level_scatter"]
        ax.plot(axial[:len(ls)], [x if x is not None else math.nan for x in ls], "o-", ms=3,
                label=f"{r['cells']} x {r['cells']}")
    ax.set_yscale("log")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("scatter of the stress increment [-]")
    ax.set_title("along the path")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)

    ax = axes[2]
    samples = read_csv(os.path.join(directory, "size_scatter_samples.csv"))
    colours = {r["cells"]: f"C{k}" for k, r in enumerate(rows)}
    paths = {}
    for row in samples:
        key = (int(row["cells"]), int(row["template"]))
        q = row["q_over_p"]
        paths.setdefault(key, []).append(
            (-100. * float(row["strain_yy"]), float(q) if q else math.nan))
    labelled = set()
    for (cells, _), pts in sorted(paths.items()):
        lab = None if cells in labelled else f"{cells} x {cells}"
        labelled.add(cells)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colours.get(cells, "k"),
                lw=0.7, label=lab)
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("q/p [-]")
    ax.set_title("every sample")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(f"RVE size against scatter: {s['settings']['samples']} samples per size, "
                 f"increment {increment} per level")
    fig.tight_layout()
    out = os.path.join(directory, "size_scatter.png")
    fig.savefig(out, dpi=110)
    print(f"plot_size_scatter: wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_size_scatter.py DIR")
    main(sys.argv[1])
