#!/usr/bin/python3
"""Plots of `fedem through-peak`: DIR/through_peak.csv and DIR/summary.json ->
DIR/through_peak.png; DIR/runs/METHOD/pq_path.csv, DIR/standalone_d2w.csv and
DIR/summary.json -> DIR/onset.png.

Left: the platen force against the axial strain of every tangent method (compression
positive, the peak marked). Right: the Newton iterations of each accepted step against the
axial strain, steps that were cut marked with a cross and the number of cuts; a method that
failed ends with its step marked at the top.

onset.png, left: each method's path q/p against p (pq_path.csv of its run), its peak (*), its
loss of ellipticity (v) and first negative second-order work (D); the standalone RVE's trials
at its pressure (filled: at rest, open: not at rest) and its largest stable q/p (dashed).
Right: the standalone d2W(θ) of each map state (the d2W < 0 cone is where a curve is below 0)
and the direction θ of each method's stress increment at its first negative d2W (vertical).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv  # noqa: E402

STYLE = {"probe": ("C0", "o"), "condensed": ("C1", "s"), "elastic": ("C2", "^")}


def main(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    rows = read_csv(os.path.join(directory, "through_peak.csv"))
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
    title = "fedem through-peak: %s%s" % (os.path.basename(s["problem"]),
                                          " (--quick)" if s["quick"] else "")
    fig.suptitle(title)
    fig.tight_layout()
    out = os.path.join(directory, "through_peak.png")
    fig.savefig(out, dpi=110)
    print("wrote " + out)
    plot_onset(directory, s, title)


def plot_onset(directory, s, title):
    st = s.get("standalone")
    if st is None:
        return
    fig, ax = plt.subplots(1, 2, figsize=(13, 5))
    for m in s["methods"]:
        name = m["method"]
        color, marker = STYLE.get(name, ("k", "x"))
        path = os.path.join(directory, "runs", name, "pq_path.csv")
        if os.path.exists(path):
            rows = [r for r in read_csv(path) if float(r["p_Pa"]) > 0]
            ax[0].plot([1e-3 * float(r["p_Pa"]) for r in rows],
                       [float(r["q_Pa"]) / float(r["p_Pa"]) for r in rows],
                       "-", color=color, lw=1, label=name)
        for key, mark, what in (("peak_state", "*", "peak"),
                                ("loss_of_ellipticity", "v", "det A <= 0"),
                                ("negative_second_order_work", "D", "d2W < 0")):
            x = m[key]
            if x is not None:
                ax[0].plot(1e-3 * x["p_Pa"], x["q_over_p"], mark, color=color, ms=10, mec="k",
                           label="%s: %s, step %d" % (name, what, x["step"]))
        neg = m["negative_second_order_work"]
        if neg is not None and neg["stress_increment_theta_deg"] is not None:
            ax[1].axvline(neg["stress_increment_theta_deg"], color=color, ls="--",
                          label="%s: dsigma at d2W < 0 (step %d)" % (name, neg["step"]))
    if st["ran"]:
        p = 1e-3 * st["pressure_Pa"]
        for t in st["trials"]:
            ax[0].plot(p, t["q_over_p"], "o", color="k", ms=6,
                       mfc="k" if t["stable"] else "none")
        ax[0].axhline(st["stable_q_over_p"], color="k", ls="--", lw=0.8,
                      label="standalone: largest q/p at rest (%.3f at %.0f kPa)" %
                      (st["stable_q_over_p"], p))
        d2w = os.path.join(directory, "standalone_d2w.csv")
        rows = read_csv(d2w) if os.path.exists(d2w) else []
        for ratio in sorted({r["q_over_p"] for r in rows}, key=float):
            mine = [r for r in rows if r["q_over_p"] == ratio]
            ax[1].plot([float(r["theta_deg"]) for r in mine],
                       [1e9 * float(r["d2W_measured"]) for r in mine], "-o", ms=3,
                       label="standalone q/p = %.3f" % float(ratio))
    ax[1].axhline(0, color="k", lw=0.8)
    ax[0].set_xlabel("p [kPa]")
    ax[0].set_ylabel("q/p")
    ax[0].set_title("onsets of the FE x DEM run and the standalone RVE's trials "
                    "(o at rest, open: not)", fontsize=9)
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("stress direction theta in (dp, dq) [deg]")
    ax[1].set_ylabel("standalone d2W = dsigma.deps/|dsigma|^2 [1/GPa]")
    ax[1].set_xlim(0, 360)
    ax[1].set_title("standalone d2W map at p = %.0f kPa: %s" %
                    (1e-3 * (st["pressure_Pa"] or 0), st["status"]), fontsize=9)
    ax[1].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    out = os.path.join(directory, "onset.png")
    fig.savefig(out, dpi=110)
    print("wrote " + out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_through_peak.py DIR")
    main(sys.argv[1])
