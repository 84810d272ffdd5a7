#!/usr/bin/python3
"""Plot of `fedem through-peak`: DIR/through_peak.csv and DIR/summary.json ->
DIR/through_peak.png.

Left: the platen force against the axial strain of every tangent method (compression
positive, the peak marked). Right: the Newton iterations of each accepted step against the
axial strain, steps that were cut marked with a cross and the number of cuts; a method that
failed ends with its step marked at the top.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"probe": ("C0", "o"), "condensed": ("C1", "s"), "elastic": ("C2", "^")}


def main(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(directory, "through_peak.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    fig, ax = plt.subplots(1, 2, figsize=(13, 5))
    top = max([int(r["newton_iterations"]) for r in rows] + [1])
    for m in s["methods"]:
        name = m["method"]
        color, marker = STYLE.get(name, ("k", "x"))
        mine = [r for r in rows if r["method"] == name]
        strain = [100 * float(r["axial_strain"]) for r in mine]
        force = [-1e-3 * float(r["platen_force_N_per_m"]) for r in mine]
        its = [int(r["newton_iterations"]) for r in mine]
        label = name + ("" if m["ok"] else " (failed at step %s)" % m["failed_step"])
        ax[0].plot(strain, force, "-", color=color, marker=marker, ms=4, label=label)
        if m["peak_step"]:
            k = m["peak_step"] - 1
            ax[0].plot(strain[k], force[k], "*", color=color, ms=14, mec="k")
        ax[1].plot(strain, its, "-", color=color, marker=marker, ms=4,
                   label="%s: %d iterations, %d cuts" % (name, m["newton_iterations"], m["cuts"]))
        for r, x, y in zip(mine, strain, its):
            if int(r["cuts"]) > 0:
                ax[1].plot(x, y, "x", color="k", ms=10, mew=2)
                ax[1].annotate("%s cut%s" % (r["cuts"], "s" if int(r["cuts"]) > 1 else ""),
                               (x, y), fontsize=7, xytext=(4, 4), textcoords="offset points")
        if not m["ok"] and strain:
            ax[1].axvline(strain[-1], color=color, ls=":", lw=1)
        if m["peak_step"]:
            ax[1].axvline(strain[m["peak_step"] - 1], color=color, ls="--", lw=0.8)
    ax[0].set_xlabel("axial strain [%]")
    ax[0].set_ylabel("platen force, compression positive [kN/m]")
    ax[0].set_title("load-displacement (* peak)")
    ax[0].legend(fontsize=8)
    ax[1].set_xlabel("axial strain [%]")
    ax[1].set_ylabel("Newton iterations of the accepted attempt")
    ax[1].set_ylim(0, top + 2)
    ax[1].set_title("iterations per step (x: step cut; dashed: peak; dotted: last step "
                    "of a failed run)", fontsize=9)
    ax[1].legend(fontsize=8)
    fig.suptitle("fedem through-peak: %s%s" % (os.path.basename(s["problem"]),
                                                " (--quick)" if s["quick"] else ""))
    fig.tight_layout()
    out = os.path.join(directory, "through_peak.png")
    fig.savefig(out, dpi=110)
    print("wrote " + out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_through_peak.py DIR")
    main(sys.argv[1])
