#!/usr/bin/env python3
"""Plots of `rve limits`, one PNG per sweep: limits_dt.png (largest energy ratio against
dt/ts per integrator and damping, blow-ups marked, the measured critical dt and the
estimate), limits_rate.png (relative change at half the rate against the loading rate, the
5 % line), limits_membrane.png (status against theta_th) and limits_relaxation.png (kinetic
energy over its tolerance scale against the relaxation budget). Usage: plot_limits.py DIR"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

COLOURS = {"ok": "tab:green", "blow_up": "tab:red", "not_quasi_static": "tab:orange",
           "membrane_detached": "tab:purple", "membrane_flipping": "tab:pink",
           "chatter": "tab:brown", "not_relaxed": "tab:grey"}


def cases(s, sweep):
    return [c for c in s["cases"] if c["sweep"] == sweep]


def plot_dt(s, d):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    variants = []
    for c in cases(s, "time_step"):
        if c["variant"] not in variants:
            variants.append(c["variant"])
    for k, v in enumerate(variants):
        pts = [c for c in cases(s, "time_step") if c["variant"] == v]
        colour = "C%d" % k
        ax.plot([c["value"] for c in pts], [c["measure"] or 1 for c in pts], "-", color=colour,
                lw=1, label=v)
        for c in pts:
            ax.scatter([c["value"]], [c["measure"] or 1], color=colour, s=25,
                       marker="x" if c["status"] == "blow_up" else "o", zorder=4)
    for k, row in enumerate(s["critical_time_step"]):
        ls = "-" if row["damped"] else "--"
        ax.axvline(row["measured_dt_over_ts"], color="C%d" % k, ls=ls, lw=0.8, alpha=0.6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("dt / ts")
    ax.set_ylabel("largest total energy / initial (x: blow-up)")
    ax.set_title("time step through its critical value (vertical lines: measured critical dt)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(d + "/limits_dt.png", dpi=110)
    plt.close(fig)


def plot_rate(s, d):
    fig, ax = plt.subplots(figsize=(6, 4))
    pts = cases(s, "loading_rate")
    x = [c["value"] for c in pts if c["measure"] is not None]
    y = [100 * c["measure"] for c in pts if c["measure"] is not None]
    ax.plot(x, y, "-", color="k", lw=1)
    for c in pts:
        if c["measure"] is not None:
            ax.scatter([c["value"]], [100 * c["measure"]], color=COLOURS[c["status"]], s=30,
                       zorder=4)
    ax.axhline(100 * s["qs_tolerance"], color="grey", ls=":", label="5 % criterion")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("loading (strain) rate [1/s]")
    ax.set_ylabel("change of the response at half the rate [%]")
    ax.set_title("loading rate through the quasi-static limit")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d + "/limits_rate.png", dpi=110)
    plt.close(fig)


def label(c):
    """Short label of a status case: where the membrane failed, or the integrator and dt."""
    if c["sweep"] == "membrane":
        if c["step"] is None or c["status"] == "ok":
            return ""
        return "ε1 = %.3g" % c["measure"] if c["measure"] else "compression"
    return c["variant"].split(",")[0].replace(" (c0 = 3/16)", " 3/16")


def plot_status(s, d, sweep, name, xlabel, scale, logx):
    fig, ax = plt.subplots(figsize=(6, 3.5))
    pts = cases(s, sweep)
    statuses = []
    for c in pts:
        if c["status"] not in statuses:
            statuses.append(c["status"])
    seen = {}
    for c in pts:
        y = statuses.index(c["status"])
        ax.scatter([c["value"] / scale], [y], color=COLOURS[c["status"]], s=60, zorder=4)
        key = (round(c["value"] / scale, 3), y)
        k = seen.get(key, 0)
        seen[key] = k + 1
        ax.annotate(label(c), (c["value"] / scale, y), fontsize=6, rotation=30,
                    xytext=(3, 5 + 9 * k), textcoords="offset points")
    ax.set_yticks(range(len(statuses)))
    ax.set_yticklabels(statuses)
    ax.set_ylim(-0.5, len(statuses) - 0.5)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_title(sweep + ": status of each case")
    fig.tight_layout()
    fig.savefig(d + "/" + name, dpi=110)
    plt.close(fig)


def main(d):
    with open(d + "/summary.json") as f:
        s = json.load(f)
    plot_dt(s, d)
    plot_rate(s, d)
    plot_status(s, d, "membrane", "limits_membrane.png", "θth / π", 3.141592653589793, False)
    plot_status(s, d, "relaxation", "limits_relaxation.png", "relaxation budget [steps]", 1.0,
                True)


if __name__ == "__main__":
    main(sys.argv[1])
