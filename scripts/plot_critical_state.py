#!/usr/bin/python3
"""Plots of `rve critical-state` (TARGETS.md B4): sigma1 - sigma2 and the void ratio e vs the
axial strain eps1 of the dense and the loose sample, one column per seed, with the residual
window and, for the first seed, the half-rate runs of the quasi-static check. Usage:
plot_critical_state.py DIR (reads DIR/summary.json and DIR/curves.csv; writes
DIR/critical_state.png)."""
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
    rows = read_csv(os.path.join(directory, "curves.csv"))
    seeds = [str(x["seed"]) for x in s["samples"]]
    rate = s["strain_rate_per_s"]
    lo, hi = s["residual_window"]
    fig, axes = plt.subplots(2, len(seeds), figsize=(3.2 * len(seeds) + 1, 6.5), squeeze=False,
                             sharex=True)
    colours = {"dense": "tab:red", "loose": "tab:blue"}
    for col, seed in enumerate(seeds):
        for kind in ("dense", "loose"):
            for half in (False, True):
                sel = [r for r in rows if r["seed"] == seed and r["sample"] == kind
                       and (float(r["rate_per_s"]) < rate) == half]
                if not sel:
                    continue
                eps = [float(r["eps1"]) for r in sel]
                style = dict(color=colours[kind], lw=0.6 if half else 1.0,
                             ls=":" if half else "-")
                label = kind + (" (half rate)" if half else "")
                axes[0][col].plot(eps, [float(r["q_Pa"]) / 1e3 for r in sel], label=label,
                                  **style)
                axes[1][col].plot(eps, [float(r["void_ratio"]) for r in sel], label=label,
                                  **style)
        sample = s["samples"][col]
        for row, key, scale in ((0, "residual_q_Pa", 1e3), (1, "residual_void_ratio", 1)):
            ax = axes[row][col]
            ax.axvspan(lo, hi, color="0.9", zorder=0)
            for kind in ("dense", "loose"):
                v = sample[kind][key]
                if v is not None:
                    ax.hlines(v / scale, lo, hi, color=colours[kind], lw=2, alpha=0.6)
        axes[0][col].set_title("seed %s: Δe/e = %.3f, Δq/q = %.3f" % (
            seed, sample["void_ratio_difference"] or float("nan"),
            sample["q_difference"] or float("nan")), fontsize=8)
        axes[1][col].set_xlabel("ε1 (compression > 0)")
    axes[0][0].set_ylabel("σ1 − σ2 [kPa]")
    axes[1][0].set_ylabel("void ratio e")
    axes[0][0].legend(fontsize=7)
    t = s["targets"]
    fig.suptitle("critical state at p0 = %.0f kPa, %d×%d cells, rate %g /s:\nB4 void ratio %s, "
                 "residual q %s" % (s["p0_Pa"] / 1e3, s["cells"], s["cells"], rate,
                                    t["B4_void_ratio"], t["B4_residual_q"]), fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "critical_state.png"), dpi=120)


if __name__ == "__main__":
    main(sys.argv[1])
