#!/usr/bin/python3
"""Plots of `rve stability` (MODEL.md §7): the stable/unstable trials and the fitted failure
line in the (p, q) plane, and the d2W map (polar, one curve per state). Usage:
plot_stability.py DIR (reads DIR/summary.json, DIR/trials.csv, DIR/d2w_map.csv; writes
DIR/failure_line.png and DIR/d2w_map.png)."""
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
    trials = read_csv(os.path.join(directory, "trials.csv"))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for stable, marker, label in (("1", "o", "comes to rest"), ("0", "x", "does not come to rest")):
        pts = [(float(t["p_Pa"]) / 1e3, float(t["q_over_p"]) * float(t["p_Pa"]) / 1e3)
               for t in trials if t["stable"] == stable and t["half_rate"] == "0"]
        if pts:
            ax.plot([x for x, _ in pts], [y for _, y in pts], marker, label=label)
    line = s["failure_line"]
    ps = sorted({float(t["p_Pa"]) for t in trials})
    if line["qc_Pa"] is not None and line["beta"] is not None and ps:
        grid = [ps[0] * (ps[-1] / ps[0]) ** (k / 50) for k in range(51)]
        ax.plot([p / 1e3 for p in grid],
                [line["qc_Pa"] * (p / line["p_ref_Pa"]) ** line["beta"] / 1e3 for p in grid], "-",
                label="q = %.1f kPa (p/%.0f kPa)^%.3f" %
                (line["qc_Pa"] / 1e3, line["p_ref_Pa"] / 1e3, line["beta"]))
    ax.set_xlabel("p [kPa]")
    ax.set_ylabel("q [kPa]")
    ax.set_title("failure line by the stability search")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "failure_line.png"), dpi=120)
    plt.close(fig)

    rows = read_csv(os.path.join(directory, "d2w_map.csv"))
    states = sorted({(float(r["p_Pa"]), float(r["q_over_p"])) for r in rows})
    if states:
        fig = plt.figure(figsize=(5.5, 5.5))
        ax = fig.add_subplot(projection="polar")
        lo, hi = 0.0, 0.0
        for p, ratio in states:
            sel = [r for r in rows if float(r["p_Pa"]) == p and float(r["q_over_p"]) == ratio]
            th = [math.radians(float(r["theta_deg"])) for r in sel + sel[:1]]
            # normalised by the mean, so states at different pressures compare
            v = [float(r["d2W_measured"]) if r["d2W_measured"] else float("nan") for r in sel + sel[:1]]
            mean = sum(x for x in v[:-1] if x == x) / max(1, len(v) - 1)
            v = [x / mean for x in v]
            lo, hi = min(lo, min(v)), max(hi, max(v))
            ax.plot(th, v, "o-", ms=3, label="p = %.0f kPa, q/p = %.2f" % (p / 1e3, ratio))
        ax.set_rlim(lo * 1.1, hi * 1.1)
        ax.set_title("d2W(θ) / mean (measured)", fontsize=9)
        ax.legend(fontsize=6, loc="lower left")
        fig.tight_layout()
        fig.savefig(os.path.join(directory, "d2w_map.png"), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
