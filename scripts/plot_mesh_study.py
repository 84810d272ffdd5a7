#!/usr/bin/python3
"""Plot of `fedem mesh-study`: DIR/summary.json and DIR/runs/mesh_*/points.h5 ->
DIR/mesh_study.png.

    plot_mesh_study.py DIR [REFERENCE]

REFERENCE: a directory with runs/mesh_NXxNY/load_displacement.csv of another model of the
same meshes (e.g. full DEM against the adaptive layer), drawn dashed beside each mesh's
curve where it exists.

Top row: the shear strain of the last output of each mesh (h, h/sqrt(2), h/2), with the
measured band axes. Bottom: the band width against the element size (a local continuum's
band follows h), the platen force against the axial strain, and the largest shear strain
against the axial strain (the small-strain limit: 0.05 and 0.1 marked).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
from plot_common import read_csv  # noqa: E402


def last_field(directory):
    import h5py  # only here, so that the module imports without h5py

    with h5py.File(os.path.join(directory, "points.h5"), "r") as f:
        xy = f["coordinates"][()]
        groups = sorted(k for k in f.keys() if k.startswith("output_"))
        return xy, f[groups[-1]]["shear_strain"][()]


def curve(directory, height):
    path = os.path.join(directory, "load_displacement.csv")
    rows = read_csv(path)
    e = [-100. * float(r["boundary_displacement_m"]) / height for r in rows]
    force = [-1e-3 * float(r["reaction_force_N_per_m"]) for r in rows]
    return e, force


def main(directory, reference=None):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    meshes = s["meshes"]
    fig = plt.figure(figsize=(4.2 * max(3, len(meshes)), 11))
    n = len(meshes)
    height = None
    for k, m in enumerate(meshes):
        name = "mesh_%dx%d" % (m["cells_x"], m["cells_y"])
        run = os.path.join(directory, "runs", name)
        ax = fig.add_subplot(2, max(3, n), k + 1)
        try:
            xy, v = last_field(run)
        except (OSError, KeyError, IndexError) as e:
            ax.set_title("%s: %s" % (name, e), fontsize=8)
            continue
        height = xy[:, 1].max() + xy[:, 1].min()  # Gauss points are symmetric about H/2
        t = ax.tricontourf(mtri.Triangulation(xy[:, 0], xy[:, 1]), v, 30, cmap="viridis")
        fig.colorbar(t, ax=ax, label="shear strain")
        for b in m["band_arm_measurements"]:
            a = math.radians(b["angle_deg"])
            L = 0.5 * (xy[:, 0].max() - xy[:, 0].min())
            cx, cy = b["center_x_m"], b["center_y_m"]
            ax.plot([cx - L * math.cos(a), cx + L * math.cos(a)],
                    [cy - L * math.sin(a), cy + L * math.sin(a)], "w--", lw=1)
        ax.set_xlim(xy[:, 0].min(), xy[:, 0].max())
        ax.set_ylim(xy[:, 1].min(), xy[:, 1].max())
        ax.set_aspect("equal")
        w = m["band_width_m"]
        ax.set_title("%d x %d, h = %.2f mm\n%s, incl. %s, width %s" % (
            m["cells_x"], m["cells_y"], 1e3 * m["h_m"], m["band_kind"],
            "%.1f deg" % m["band_inclination_deg"] if m["band_inclination_deg"] is not None
            else "-", "%.2f mm = %.2f h" % (1e3 * w, w / m["h_m"]) if w is not None else "-"),
            fontsize=9)
    cols = max(3, n)
    ax = fig.add_subplot(2, cols, cols + 1)
    hs = [1e3 * m["h_m"] for m in meshes if m["band_width_m"] is not None]
    ws = [1e3 * m["band_width_m"] for m in meshes if m["band_width_m"] is not None]
    ax.plot(hs, ws, "o-", label="measured band width")
    if hs:
        top = max(hs)
        ax.plot([0, top], [0, top * ws[0] / hs[0]], "k:", lw=1, label="width proportional to h")
    ax.set_xlabel("element size h [mm]")
    ax.set_ylabel("band width [mm]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, cols, cols + 2)
    for m in meshes:
        name = "mesh_%dx%d" % (m["cells_x"], m["cells_y"])
        try:
            e, force = curve(os.path.join(directory, "runs", name), height or 0.1)
            line, = ax.plot(e, force, label="%d x %d" % (m["cells_x"], m["cells_y"]))
        except OSError:
            continue
        if reference:
            try:
                e, force = curve(os.path.join(reference, "runs", name), height or 0.1)
                ax.plot(e, force, "--", color=line.get_color(), lw=1,
                        label="%d x %d, %s" % (m["cells_x"], m["cells_y"],
                                               os.path.basename(os.path.normpath(reference))))
            except OSError:
                pass
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("platen force [kN/m]")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, cols, cols + 3)
    for m in meshes:
        ax.plot([100. * e for e in m["output_axial_strain"]], m["output_max_shear_strain"],
                label="%d x %d" % (m["cells_x"], m["cells_y"]))
    for level in (0.05, 0.1):
        ax.axhline(level, color="grey", ls=":", lw=1)
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("largest shear strain [-]")
    ax.legend(fontsize=8)
    fig.suptitle("fedem mesh-study: %s" % os.path.basename(s["problem"]))
    fig.tight_layout()
    out = os.path.join(directory, "mesh_study.png")
    fig.savefig(out, dpi=80)
    print("wrote", out)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: plot_mesh_study.py DIR [REFERENCE]")
    main(*sys.argv[1:])
