#!/usr/bin/python3
"""Plots of an `rve cyclic` run: usage plot_cyclic.py DIR.

Reads DIR/cycles.csv, DIR/loops.csv, DIR/summary.json (and DIR/control.csv) and writes
  DIR/gamma_cycles.png       gamma_N versus N (every sample, the first in black) with the
                             ratcheting regimes' fitted lines (all of the first sample, the
                             longest of the others), and the mu = infinity controls;
  DIR/volume_fraction.png    Phi_N versus N (every sample);
  DIR/hysteresis.png         q = sigma1 - sigma2 versus gamma, one loop per cycle (colour ~ N).
Signs: compression positive, gamma = eps1 - eps2, axis 1 = y (axial), axis 2 = x (lateral).
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_cyclic.py DIR")
    d = sys.argv[1]
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    cycles = read_csv(os.path.join(d, "cycles.csv"))
    seed = cycles[0]["seed"] if cycles else None

    fig, ax = plt.subplots(figsize=(6, 4.5))
    mu = summary.get("friction")
    seeds = sorted({r["seed"] for r in cycles}, key=int)
    per_sample = {str(p["seed"]): p for p in summary.get("per_sample", [])}
    for k, sd in enumerate(seeds):
        rows = [r for r in cycles if r["seed"] == sd]
        ns = [int(r["n"]) for r in rows]
        gs = [float(r["gamma"]) for r in rows]
        label = None
        if k == 0:
            label = rf"$\mu$ = {mu:g}" if mu is not None else r"$\mu = \infty$"
            label += f", seed {sd}" if len(seeds) > 1 else ""
        elif k == 1:
            label = "other seeds"
        ax.plot(ns, gs, ".-" if k == 0 else "-", color="k" if k == 0 else "0.6", ms=3, lw=0.8,
                label=label, zorder=3 if k == 0 else 2)
        byn = dict(zip(ns, gs))
        reg = (per_sample.get(sd) or {}).get("longest_regime")
        regs = summary.get("regimes", []) if k == 0 else ([reg] if reg else [])
        for g in regs:
            a, b, rate = g["first"], g["last"], g["rate_per_cycle"]
            if a in byn:
                ax.plot([a, b], [byn[a], byn[a] + rate * (b - a)], "r-", lw=1.5, zorder=4,
                        label="regimes (R$^2$ ≥ 0.95)" if (k == 0 and g is regs[0]) else None)
    ctl = os.path.join(d, "control.csv")
    if os.path.exists(ctl):
        c = read_csv(ctl)
        for k, sd in enumerate(sorted({r.get("seed", seed) for r in c}, key=lambda x: int(x))):
            rows = [r for r in c if r.get("seed", seed) == sd]
            ax.plot([int(r["n"]) for r in rows], [float(r["gamma"]) for r in rows], "b.-", ms=2,
                    lw=0.6, label=r"$\mu = \infty$ control" if k == 0 else None)
    ax.set_xlabel("cycle N")
    ax.set_ylabel(r"$\gamma_N = \varepsilon_1 - \varepsilon_2$")
    ax.legend(fontsize=8)
    ax.set_title(rf"cyclic loading, $\Delta\sigma$ = {summary.get('amplitude', 0):g} $p_0$")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "gamma_cycles.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, sd in enumerate(seeds):
        rows = [r for r in cycles if r["seed"] == sd]
        ax.plot([int(r["n"]) for r in rows], [float(r["volume_fraction"]) for r in rows],
                ".-" if k == 0 else "-", color="k" if k == 0 else "0.6", ms=3, lw=0.8,
                label=f"seed {sd}" if k == 0 else ("other seeds" if k == 1 else None))
    if len(seeds) > 1:
        ax.legend(fontsize=8)
    ax.set_xlabel("cycle N")
    ax.set_ylabel(r"volume fraction $\Phi_N$")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "volume_fraction.png"), dpi=120)
    plt.close(fig)

    loops = [r for r in read_csv(os.path.join(d, "loops.csv")) if r["seed"] == seed]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    nmax = max([int(r["n"]) for r in loops] or [1])
    cmap = plt.get_cmap("viridis")
    for k in range(1, nmax + 1):
        pts = [r for r in loops if int(r["n"]) == k]
        ax.plot([float(r["gamma"]) for r in pts], [float(r["q_Pa"]) / 1e3 for r in pts],
                color=cmap((k - 1) / max(1, nmax - 1)), lw=0.8)
    ax.set_xlabel(r"$\gamma = \varepsilon_1 - \varepsilon_2$")
    ax.set_ylabel(r"$\sigma_1 - \sigma_2$ [kPa]")
    ax.set_title("hysteresis loops (colour: cycle)")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "hysteresis.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
