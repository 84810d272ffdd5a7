#!/usr/bin/python3
"""Plots of `rve superposition` (MODEL.md §7): gamma vs e of the proportional path and of the
stair paths, and Delta eps vs the step size with the fitted line. Usage:
plot_superposition.py DIR (reads DIR/summary.json and DIR/paths.csv; writes
DIR/superposition.png)."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv  # noqa: E402


def main(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    rows = read_csv(os.path.join(directory, "paths.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    ax = axes[0]
    keys = []
    for r in rows:
        k = (r["path"], r["dsigma_over_p0"])
        if k not in keys:
            keys.append(k)
    for path, step in keys:
        sel = [r for r in rows if r["path"] == path and r["dsigma_over_p0"] == step]
        label = path if path != "stair" else "stair, Δσ = %s p0" % step
        style = "-" if path.startswith("proportional") else ".-"
        ax.plot([float(r["e"]) for r in sel], [float(r["gamma"]) for r in sel], style, ms=3,
                lw=1, label=label)
    ax.set_xlabel("e (compression > 0)")
    ax.set_ylabel("γ")
    ax.set_title("proportional path (σ2 = p0) and stair paths")
    ax.legend(fontsize=6)
    ax = axes[1]
    st = [x for x in s["steps"] if x["delta_eps"] is not None]
    ax.plot([x["dsigma_over_p0"] for x in st], [x["delta_eps"] for x in st], "o")
    fit = s["fit"]
    if fit["slope"] is not None and st:
        xs = [0, max(x["dsigma_over_p0"] for x in st)]
        ax.plot(xs, [fit["intercept"] + fit["slope"] * x for x in xs], "-",
                label="Δε = %.3g Δσ/p0 + %.3g" % (fit["slope"], fit["intercept"]))
        ax.legend(fontsize=7)
    ax.set_xlabel("Δσ / p0")
    ax.set_ylabel("Δε = max |γ(e) − γ0(e)|")
    ax.set_title("superposition test")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "superposition.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
