#!/usr/bin/python3
"""Plots of a dem_demo run (examples/wall_compression): usage plot_demo.py DIR.

Reads DIR/history.csv and DIR/final_{grains,contacts}.csv and writes
  DIR/stress_strain.png  deviator (sigma1 - sigma2) and volumetric strain versus axial
                         strain during the axial phase, strains from the isotropic state;
  DIR/snapshot.png       grains coloured by their pressure (or slip with --field slip)
                         with the force chains (|f| > mean |f|, width ~ |f|, red = sliding).
Signs as in the files: compression positive, axis 1 = y (axial), axis 2 = x.
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from plot_common import read_csv  # noqa: E402


def plot_stress_strain(directory):
    rows = [r for r in read_csv(os.path.join(directory, "history.csv")) if r["phase"] == "axial"]
    if not rows:
        print("plot_demo.py: no axial rows in history.csv", file=sys.stderr)
        return
    iso = read_csv(os.path.join(directory, "history.csv"))
    iso = [r for r in iso if r["phase"] == "isotropic"][-1]
    e1 = [100 * (float(r["eps1"]) - float(iso["eps1"])) for r in rows]
    ev = [100 * (float(r["epsv"]) - float(iso["epsv"])) for r in rows]
    q = [(float(r["sigma1"]) - float(r["sigma2"])) / 1e3 for r in rows]
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(6, 6))
    ax[0].plot([0] + e1, [0] + q, color="C0")
    ax[0].set_ylabel(r"$\sigma_1 - \sigma_2$ [kPa]")
    ax[0].grid(alpha=0.3)
    ax[1].plot([0] + e1, [0] + ev, color="C1")
    ax[1].set_ylabel(r"$\varepsilon_v$ [%] (compaction +)")
    ax[1].set_xlabel(r"$\varepsilon_1$ [%] from the isotropic state (compression +)")
    ax[1].grid(alpha=0.3)
    fig.suptitle("dem_demo: axial wall compression at constant lateral stress")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "stress_strain.png"), dpi=120)
    plt.close(fig)


def plot_snapshot(directory, field):
    grains = {}
    values = {}
    centroids = {}
    for r in read_csv(os.path.join(directory, "final_grains.csv")):
        g = int(r["grain"])
        grains.setdefault(g, []).append((float(r["x"]), float(r["y"])))
        values[g] = float(r[field])
        centroids[g] = (float(r["cx"]), float(r["cy"]))
    ids = sorted(grains)
    fig, ax = plt.subplots(figsize=(7, 7))
    scale = 1e3 if field == "pressure" else 1e6
    polys = PolyCollection([grains[g] for g in ids], array=[values[g] / scale for g in ids],
                           cmap="viridis", edgecolors="0.3", linewidths=0.3)
    ax.add_collection(polys)
    fig.colorbar(polys, ax=ax, shrink=0.8,
                 label="grain pressure p [kPa] (compression +)" if field == "pressure"
                 else r"accumulated slip $\xi$ [$\mu$m]")

    contacts = [r for r in read_csv(os.path.join(directory, "final_contacts.csv"))
                if r["kind"] == "grain"]
    if contacts:
        mags = [(float(r["fx"]) ** 2 + float(r["fy"]) ** 2) ** 0.5 for r in contacts]
        mean = sum(mags) / len(mags)
        segs, widths, colours = [], [], []
        for r, f in zip(contacts, mags):
            if mean <= 0 or f <= mean:
                continue
            i, j = int(r["i"]), int(r["j"])
            pt = (float(r["x"]), float(r["y"]))
            segs.append([centroids[i], pt, centroids[j]])
            widths.append(1.2 * f / mean)
            colours.append("tab:red" if r["sliding"] == "1" else "black")
        ax.add_collection(LineCollection(segs, linewidths=widths, colors=colours))
    xs = [x for g in ids for x, _ in grains[g]]
    ys = [y for g in ids for _, y in grains[g]]
    ax.set_xlim(min(xs), max(xs))
    ax.set_ylim(min(ys), max(ys))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m] (axis 1)")
    ax.set_title("final state: force chains |f| > mean |f| (red: sliding)")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "snapshot.png"), dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("directory", help="output directory of dem_demo")
    parser.add_argument("--field", choices=["pressure", "slip"], default="pressure",
                        help="per-grain scalar of snapshot.png")
    args = parser.parse_args()
    plot_stress_strain(args.directory)
    plot_snapshot(args.directory, args.field)
    print("plot_demo.py: wrote stress_strain.png and snapshot.png in " + args.directory,
          file=sys.stderr)


if __name__ == "__main__":
    main()
