#!/usr/bin/python3
"""Plots of an `rve biaxial` run: usage plot_biaxial.py DIR.

Reads DIR/curves.csv, DIR/peaks.csv, DIR/summary.json, DIR/snapshot_grains.csv and
DIR/grain_stress.csv and writes
  DIR/stress_strain.png    (sigma1 - sigma2) versus eps1, one colour per pressure;
  DIR/volumetric.png       eps_v versus eps1 (compaction positive);
  DIR/mohr_coulomb.png     Mohr circles at the peaks with the failure line of the mean
                           friction angle (tau = sigma tan phi through the origin);
  DIR/snapshot_slip.png    grains of the snapshot run coloured by their slip after the peak,
                           the fitted shear band direction, Coulomb and Roscoe directions;
  DIR/snapshot_stress.png  per-grain principal stresses as crosses (length ~ magnitude).
Signs: compression positive, axis 1 = y (axial), axis 2 = x (lateral).
"""

import json
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from plot_common import read_csv  # noqa: E402


def num(x):
    return float(x) if x not in ("", None) else float("nan")


def curves(directory):
    runs = defaultdict(list)
    for r in read_csv(os.path.join(directory, "curves.csv")):
        runs[(num(r["p0_Pa"]), r["seed"])].append(r)
    pressures = sorted({k[0] for k in runs})
    cmap = plt.get_cmap("viridis")
    colour = {p: cmap(i / max(1, len(pressures) - 1)) for i, p in enumerate(pressures)}
    for name, key, label in (
        ("stress_strain.png", "q_Pa", r"$\sigma_1 - \sigma_2$ [kPa]"),
        ("volumetric.png", "eps_v", r"$\varepsilon_v$ (compaction > 0)"),
    ):
        fig, ax = plt.subplots(figsize=(6, 4.5))
        seen = set()
        for (p, seed), rows in sorted(runs.items()):
            x = [num(r["eps1"]) for r in rows]
            y = [num(r[key]) / (1e3 if key == "q_Pa" else 1) for r in rows]
            ax.plot(x, y, color=colour[p], lw=1,
                    label=None if p in seen else f"{p / 1e3:g} kPa")
            seen.add(p)
        ax.set_xlabel(r"$\varepsilon_1$")
        ax.set_ylabel(label)
        ax.axhline(0, color="grey", lw=0.5)
        ax.legend(fontsize=8)
        ax.set_title("biaxial test, membrane sides, perfect packing")
        fig.tight_layout()
        fig.savefig(os.path.join(directory, name), dpi=120)
        plt.close(fig)


def mohr(directory, summary):
    fig, ax = plt.subplots(figsize=(6, 4.5))
    smax = 0
    for fp in summary["failure_points"]:
        s1, s2 = fp["sigma1_Pa"], fp["sigma2_Pa"]
        if s1 is None:
            continue
        c, r = 0.5 * (s1 + s2) / 1e3, 0.5 * (s1 - s2) / 1e3
        t = [math.pi * k / 100 for k in range(101)]
        ax.plot([c + r * math.cos(a) for a in t], [r * math.sin(a) for a in t], lw=1,
                label=f"{fp['p0_Pa'] / 1e3:g} kPa")
        smax = max(smax, s1 / 1e3)
    phi = summary.get("friction_angle_deg")
    if phi is not None:
        tp = math.tan(math.radians(phi))
        ax.plot([0, smax], [0, smax * tp], "k--", lw=1, label=rf"$\varphi$ = {phi:.1f}°")
    ax.set_xlabel(r"$\sigma$ [kPa] (compression > 0)")
    ax.set_ylabel(r"$\tau$ [kPa]")
    ax.set_aspect("equal")
    ax.set_xlim(0, smax * 1.05 if smax > 0 else 1)
    ax.set_ylim(0, None)
    ax.legend(fontsize=7)
    ax.set_title("Mohr–Coulomb circles at the peaks")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "mohr_coulomb.png"), dpi=120)
    plt.close(fig)


def snapshots(directory, summary):
    gpath = os.path.join(directory, "snapshot_grains.csv")
    spath = os.path.join(directory, "grain_stress.csv")
    if not (os.path.exists(gpath) and os.path.exists(spath)):
        return
    polys = defaultdict(list)
    for r in read_csv(gpath):
        polys[int(r["grain"])].append((num(r["x"]), num(r["y"])))
    stress = {int(r["grain"]): r for r in read_csv(spath)}
    ids = sorted(polys)
    slip = [num(stress[i]["slip_after_peak"]) for i in ids]
    fig, ax = plt.subplots(figsize=(6, 6))
    pc = PolyCollection([polys[i] for i in ids], array=slip, cmap="inferno", edgecolors="none")
    ax.add_collection(pc)
    fig.colorbar(pc, ax=ax, shrink=0.7, label=r"slip after the peak $\xi$ [m]")
    xs = [num(stress[i]["cx"]) for i in ids]
    ys = [num(stress[i]["cy"]) for i in ids]
    cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
    half = 0.5 * (max(xs) - min(xs))
    band = summary.get("snapshot_band") or {}
    if band.get("found"):
        # The fitted band of this run through its centre (at the peak configuration).
        a = math.radians(band["raw_angle_deg"])
        bx, by, hl = band["centre_x_m"], band["centre_y_m"], 0.5 * band["length_m"]
        ax.plot([bx - hl * math.cos(a), bx + hl * math.cos(a)],
                [by - hl * math.sin(a), by + hl * math.sin(a)], "w-", lw=2.5,
                label=f"fitted band {band['angle_deg']:.1f}°")
    for key, style in (("shear_band_deg", "c-"), ("coulomb_deg", "g--"), ("roscoe_deg", "b:")):
        a = summary.get(key)
        if a is None:
            continue
        for sgn in (1, -1):
            dx, dy = half * math.cos(math.radians(a)), sgn * half * math.sin(math.radians(a))
            ax.plot([cx - dx, cx + dx], [cy - dy, cy + dy], style, lw=1,
                    label=f"{key[:-4]} {a:.1f}°" if sgn == 1 else None)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("slip after the peak (highest pressure, first sample)")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "snapshot_slip.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 6))
    ax.add_collection(PolyCollection([polys[i] for i in ids], facecolors="0.92",
                                     edgecolors="0.6", linewidths=0.3))
    smax = max(abs(num(stress[i]["sigma_major_Pa"])) for i in ids) or 1
    scale = 0.45 * math.sqrt((max(xs) - min(xs)) * (max(ys) - min(ys)) / len(ids)) / smax
    seg, col = [], []
    for i in ids:
        r = stress[i]
        a = num(r["major_angle_rad"])
        for s, ang in ((num(r["sigma_major_Pa"]), a), (num(r["sigma_minor_Pa"]), a + math.pi / 2)):
            dx, dy = scale * abs(s) * math.cos(ang), scale * abs(s) * math.sin(ang)
            x, y = num(r["cx"]), num(r["cy"])
            seg.append([(x - dx, y - dy), (x + dx, y + dy)])
            col.append("k" if s >= 0 else "r")
    ax.add_collection(LineCollection(seg, colors=col, linewidths=0.8))
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title("per-grain principal stresses (black: compression, red: tension)")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "snapshot_stress.png"), dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_biaxial.py DIR")
    directory = sys.argv[1]
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    curves(directory)
    mohr(directory, summary)
    snapshots(directory, summary)


if __name__ == "__main__":
    main()
