#!/usr/bin/env python3
"""Plot of `rve update-pareto`: CPU seconds against the error of the increment, log-log, one
colour per grain count; the front, the default protocol and the peer's point (100 steps,
0.85 %, at this run's CPU time per step of the grain count) marked. Usage: plot_update_pareto.py DIR"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(directory):
    with open(directory + "/summary.json") as f:
        s = json.load(f)
    fig, ax = plt.subplots(figsize=(7, 5))
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
    for k, n in enumerate(s["grains"]):
        c = colours[k % len(colours)]
        pts = [p for p in s["points"] if p["grains"] == n and p["error_of_increment"] > 0]
        if not pts:
            continue
        ax.scatter([p["cpu_s"] for p in pts], [p["error_of_increment"] for p in pts],
                   s=10, color=c, alpha=0.4, label="%d grains" % n)
        front = sorted([p for p in pts if p["on_front"]], key=lambda p: p["steps"])
        ax.plot([p["cpu_s"] for p in front], [p["error_of_increment"] for p in front],
                "-o", color=c, ms=4)
        for p in pts:
            if p["label"] == "default":
                ax.scatter([p["cpu_s"]], [p["error_of_increment"]], marker="*", s=200,
                           color=c, edgecolor="k", zorder=5)
            if p["label"] == "legacy":
                ax.scatter([p["cpu_s"]], [p["error_of_increment"]], marker="s", s=60,
                           facecolor="none", edgecolor=c, zorder=5)
        per_step = sorted(p["cpu_s"] / p["steps"] for p in pts if p["steps"] > 0)
        if per_step:
            ax.scatter([100 * per_step[len(per_step) // 2]], [s["peer_error_of_increment"]],
                       marker="X", s=120, color=c, edgecolor="k", zorder=5)
    ax.axhline(0.005, color="grey", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU time of one update [s]")
    ax.set_ylabel("error of the increment |σ − σ_ref| / |σ_ref − σ0|")
    ax.set_title("RVE update: lines = front, ★ default, □ legacy, X peer (100 steps, 0.85 %)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(directory + "/pareto.png", dpi=120)


if __name__ == "__main__":
    main(sys.argv[1])
