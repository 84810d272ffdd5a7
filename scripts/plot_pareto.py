#!/usr/bin/python3
"""Plot of `fedem pareto`: DIR/summary.json and DIR/runs/*/load_displacement.csv ->
DIR/pareto.png.

Left: CPU time against the load-displacement error of every setting (the front joined, the
reference and the default marked). Middle: the DEM fraction (DEM steps against the full-DEM
reference) against the same error. Right: the platen force against the axial displacement of
every setting, the reference in black.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv  # noqa: E402


def curve(directory, name):
    path = os.path.join(directory, "runs", name, "load_displacement.csv")
    if not os.path.exists(path):
        return [], []
    rows = read_csv(path)
    u = [-1e3 * float(r["boundary_displacement_m"]) for r in rows]
    force = [-1e-3 * float(r["reaction_force_N_per_m"]) for r in rows]
    return u, force


def main(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    points = [p for p in s["points"] if p["ok"]]
    default = s["default"]["name"] if s.get("default") else None
    fig, ax = plt.subplots(1, 3, figsize=(18, 5.5))
    for p in points:
        err = p["load_displacement_error"]
        x = max(err, 1e-6) if err is not None else None
        if x is None:
            continue
        marker = "k*" if p["name"] == "reference" else ("rs" if p["name"] == default else "o")
        ax[0].loglog(x, p["cpu_s"], marker, ms=10 if marker != "o" else 6)
        ax[0].annotate(p["name"], (x, p["cpu_s"]), fontsize=7, xytext=(4, 4),
                       textcoords="offset points")
        ax[1].loglog(x, p["dem_fraction"], marker, ms=10 if marker != "o" else 6)
        ax[1].annotate(p["name"], (x, p["dem_fraction"]), fontsize=7, xytext=(4, 4),
                       textcoords="offset points")
    front = sorted((p for p in points if p["on_front"]), key=lambda p: p["cpu_s"])
    if front:
        ax[0].plot([max(p["load_displacement_error"], 1e-6) for p in front],
                   [p["cpu_s"] for p in front], "C1-", lw=1, label="front")
        ax[0].legend(fontsize=8)
    ax[0].set_xlabel("load-displacement error |ΔF - ΔF_ref| / |ΔF_ref| (reference at 1e-6)")
    ax[0].set_ylabel("CPU [s]")
    ax[0].set_title("speed against accuracy (★ reference, ■ default)")
    ax[1].axhline(0.2, color="0.6", ls="--", lw=0.8)
    ax[1].text(1.1e-6, 0.21, "5x less DEM work", fontsize=7, color="0.4")
    ax[1].set_xlabel("load-displacement error")
    ax[1].set_ylabel("DEM steps / reference's")
    ax[1].set_title("DEM work against accuracy")
    for p in points:
        u, force = curve(directory, p["name"])
        if u:
            style = "k-" if p["name"] == "reference" else "-"
            ax[2].plot(u, force, style, lw=2 if p["name"] == "reference" else 1,
                       label=p["name"])
    ax[2].set_xlabel("platen displacement [mm]")
    ax[2].set_ylabel("platen force [kN/m]")
    ax[2].set_title("load-displacement curves")
    ax[2].legend(fontsize=7)
    fig.suptitle("fedem pareto: " + os.path.basename(s["problem"]) +
                 (" (--quick)" if s["quick"] else "") + ", " + s["machine"]["date_utc"])
    fig.tight_layout()
    out = os.path.join(directory, "pareto.png")
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
