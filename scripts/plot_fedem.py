#!/usr/bin/python3
"""Plots of a `fedem run` biaxial result: usage plot_fedem.py DIR.

Reads DIR/load_displacement.csv and DIR/pq_path.csv (written by `fedem run`) and writes
  DIR/load_displacement.png  platen force on the specimen [kN/m] (compression positive)
                             versus platen displacement [mm] (shortening positive), with the
                             Newton iterations of each load step;
  DIR/pq_path.png            the specimen's p-q path (MODEL.md §0: p = -(s1 + s2)/2,
                             q = -(s1 - s2)/2, 1 = axial = y, compression positive, kPa)
                             and q/p versus axial strain.
"""

import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(rows))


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


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    directory = sys.argv[1]
    plot_load_displacement(directory)
    plot_pq(directory)
    print("plot_fedem.py: wrote load_displacement.png and pq_path.png in " + directory)
    return 0


if __name__ == "__main__":
    sys.exit(main())
