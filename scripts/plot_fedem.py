#!/usr/bin/python3
"""Plots of a `fedem run` biaxial result: usage plot_fedem.py DIR [--reference CSV] (passed on to plot_band.py).

Reads DIR/load_displacement.csv and DIR/pq_path.csv (written by `fedem run`) and writes
  DIR/load_displacement.png  platen force on the specimen [kN/m] (compression positive)
                             versus platen displacement [mm] (shortening positive), with the
                             Newton iterations of each load step;
  DIR/pq_path.png            the specimen's p-q path (MODEL.md §0: p = -(s1 + s2)/2,
                             q = -(s1 - s2)/2, 1 = axial = y, compression positive, kPa)
                             and q/p versus axial strain;
  DIR/rve_pointN_TTTT.png    for each snapshot point N (Checkpoint and output/Snapshot
                             points) its RVE at the last output TTTT, from
                             rve_pointN_TTTT_{grains,contacts}.csv: grains coloured by the
                             accumulated slip xi, force chains |f| > mean |f| as lines of
                             width ~ |f| (red: sliding);
and, when DIR/points.h5 exists (and h5py is installed), the band plots of plot_band.py.
"""

import glob
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from plot_common import read_csv  # noqa: E402


def plot_load_displacement(directory):
    rows = read_csv(os.path.join(directory, "load_displacement.csv"))
    pq = read_csv(os.path.join(directory, "pq_path.csv"))
    u = [-1e3 * float(r["boundary_displacement_m"]) for r in rows]
    force = [-1e-3 * float(r["reaction_force_N_per_m"]) for r in rows]
    if len(pq) == len(rows) + 1 and float(pq[1]["sigma_axial_Pa"]) != 0:
        # the initial state (step 0): initial axial stress times the width F1 / sigma1
        width = float(rows[0]["reaction_force_N_per_m"]) / float(pq[1]["sigma_axial_Pa"])
        u.insert(0, 0.0)
        force.insert(0, -1e-3 * float(pq[0]["sigma_axial_Pa"]) * width)
    its = [int(r["newton_iterations"]) for r in rows]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(u, force, "o-")
    ax[0].set_xlabel("platen displacement (shortening) [mm]")
    ax[0].set_ylabel("platen force on the specimen, compression [kN/m]")
    ax[0].set_title("load-displacement")
    ax[0].grid(True)
    ax[1].bar(range(1, len(its) + 1), its)
    ax[1].set_xlabel("load step")
    ax[1].set_ylabel("Newton iterations")
    ax[1].set_title("Newton iterations per step")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "load_displacement.png"), dpi=120)
    plt.close(fig)


def plot_pq(directory):
    rows = read_csv(os.path.join(directory, "pq_path.csv"))
    p = [1e-3 * float(r["p_Pa"]) for r in rows]
    q = [1e-3 * float(r["q_Pa"]) for r in rows]
    eps = [100 * float(r["axial_strain"]) for r in rows]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(p, q, "o-")
    ax[0].set_xlabel("p [kPa]")
    ax[0].set_ylabel("q [kPa]")
    ax[0].set_title("p-q path (compression positive, 1 = axial)")
    ax[0].grid(True)
    ax[1].plot(eps, [qq / pp for pp, qq in zip(p, q)], "o-")
    ax[1].set_xlabel("axial strain [%]")
    ax[1].set_ylabel("q/p [-]")
    ax[1].set_title("stress ratio")
    ax[1].grid(True)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "pq_path.png"), dpi=120)
    plt.close(fig)


def plot_rve_snapshot(prefix):
    """One RVE snapshot PREFIX_{grains,contacts}.csv -> PREFIX.png."""
    grains, slip, centroids = {}, {}, {}
    for r in read_csv(prefix + "_grains.csv"):
        g = int(r["grain"])
        grains.setdefault(g, []).append((float(r["x"]), float(r["y"])))
        slip[g] = float(r["slip"])
        centroids[g] = (float(r["cx"]), float(r["cy"]))
    ids = sorted(grains)
    radius = {g: max(((x - centroids[g][0]) ** 2 + (y - centroids[g][1]) ** 2) ** 0.5
                     for x, y in grains[g]) for g in ids}
    fig, ax = plt.subplots(figsize=(6, 6))
    polys = PolyCollection([grains[g] for g in ids], array=[1e3 * slip[g] for g in ids],
                           cmap="viridis", edgecolors="0.3", linewidths=0.3)
    ax.add_collection(polys)
    fig.colorbar(polys, ax=ax, shrink=0.8, label=r"accumulated slip $\xi$ [mm]")
    contacts = [r for r in read_csv(prefix + "_contacts.csv") if r["kind"] == "grain"]
    mags = [(float(r["fx"]) ** 2 + float(r["fy"]) ** 2) ** 0.5 for r in contacts]
    mean = sum(mags) / len(mags) if mags else 0.0
    segs, widths, colours = [], [], []
    for r, f in zip(contacts, mags):
        if mean <= 0 or f <= mean:
            continue
        i, j = int(r["i"]), int(r["j"])
        ci, cj, pt = centroids[i], centroids[j], (float(r["x"]), float(r["y"]))
        # the CSV has no branch vector: a partner farther than the sum of the two radii is
        # a periodic image, drawn mirrored through the contact point
        if ((cj[0] - ci[0]) ** 2 + (cj[1] - ci[1]) ** 2) ** 0.5 > 1.05 * (radius[i] + radius[j]):
            cj = (2 * pt[0] - ci[0], 2 * pt[1] - ci[1])
        segs.append([ci, pt, cj])
        widths.append(1.5 * f / mean)
        colours.append("tab:red" if r["sliding"] == "1" else "black")
    if segs:
        ax.add_collection(LineCollection(segs, linewidths=widths, colors=colours))
    xs = [x for g in ids for x, _ in grains[g]]
    ys = [y for g in ids for _, y in grains[g]]
    ax.set_xlim(min(xs), max(xs))
    ax.set_ylim(min(ys), max(ys))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m] (axis 1)")
    ax.set_title(os.path.basename(prefix) + "\nforce chains |f| > mean |f|, width ~ |f|, "
                 "red: sliding", fontsize=9)
    fig.tight_layout()
    fig.savefig(prefix + ".png", dpi=120)
    plt.close(fig)
    return prefix + ".png"


def plot_rve_snapshots(directory):
    """The last snapshot of every snapshot point; returns the PNG names."""
    last = {}
    for path in glob.glob(os.path.join(directory, "rve_point*_grains.csv")):
        m = re.match(r"rve_point(\d+)_(\d+)_grains\.csv$", os.path.basename(path))
        if m and (m.group(1) not in last or m.group(2) > last[m.group(1)]):
            last[m.group(1)] = m.group(2)
    return [os.path.basename(plot_rve_snapshot(
        os.path.join(directory, "rve_point%s_%s" % (n, t)))) for n, t in sorted(last.items())]


def main():
    args = sys.argv[1:]
    reference = []
    if len(args) == 3 and args[1] == "--reference":
        reference = args[1:]
        args = args[:1]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    directory = args[0]
    plot_load_displacement(directory)
    plot_pq(directory)
    snapshots = plot_rve_snapshots(directory)
    if os.path.exists(os.path.join(directory, "points.h5")):
        # the shear-band plots (scripts/plot_band.py) need h5py
        try:
            import h5py  # noqa: F401
        except ImportError:
            print("plot_fedem.py: h5py not found; no band plots", file=sys.stderr)
        else:
            import plot_band
            sys.argv = [sys.argv[0], directory] + reference
            plot_band.main()
    print("plot_fedem.py: wrote load_displacement.png, pq_path.png"
          + "".join(", " + p for p in snapshots) + " in " + directory)
    return 0


if __name__ == "__main__":
    sys.exit(main())
