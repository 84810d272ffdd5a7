#!/usr/bin/python3
"""Shear-band plots of a `fedem run` biaxial result: usage plot_band.py DIR [--reference CSV].

Reads DIR/summary.json, DIR/load_displacement.csv and DIR/points.h5 (per-point fields of the
DEM RVE material, fem/point_output.cc) and writes
  DIR/band_load_displacement.png  platen force [kN/m] (compression positive) versus platen
                                  displacement [mm], the peak of summary.json marked,
                                  and with --reference the load_displacement.csv of a
                                  reference run beside it (scripts/main.sh: the committed
                                  run of examples/coupling/biaxial_band/);
  DIR/band_fields_last.png        maps (tricontour of the quadrature points, points
                                  dotted) of the shear strain accumulated since the peak
                                  (the field the band is measured in, when the run went
                                  past its peak), shear_strain, p, q, void_ratio and
                                  sliding_fraction at the last output, with the measured
                                  band axes (band_arm_measurements: a single band
                                  across the specimen, each arm of a crossing pair in
                                  its quadrant) and their widths drawn;
  DIR/band_fields_peak.png        the same at the peak step (output group of peak_step);
  DIR/band_rve_inside.png,
  DIR/band_rve_outside.png        the last RVE snapshot of the snapshot point nearest the
                                  band axes ("inside") and of the one farthest from them
                                  ("outside"), among the points of Checkpoint and
                                  output/Snapshot points (plot_fedem.plot_rve_snapshot);
                                  without a band: the points of largest and smallest
                                  shear strain.
Called by plot_fedem.py when DIR/points.h5 exists.
"""

import json
import math
import os
import re
import glob
import shutil
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_fedem  # noqa: E402
from plot_common import directory_and_reference, read_csv  # noqa: E402

FIELDS = [("shear_strain_since_peak", "shear strain since the peak [-]", 1.0),
          ("shear_strain", "shear strain [-]", 1.0),
          ("p", "p [kPa]", 1e-3),
          ("q", "q [kPa]", 1e-3),
          ("void_ratio", "void ratio e [-]", 1.0),
          ("sliding_fraction", "sliding fraction [-]", 1.0)]


def read_group(h5, group):
    xy = h5["coordinates"][()]
    g = h5[group]
    return xy, {name: g[name][()] for name, _, _ in FIELDS if name in g}


def clip(cx, cy, a, box):
    """The segment of the line through (cx, cy) at angle a [rad] inside box (x0, x1, y0, y1)."""
    x0, x1, y0, y1 = box
    c, s = math.cos(a), math.sin(a)
    lo, hi = -math.inf, math.inf
    for p, d, a0, a1 in ((cx, c, x0, x1), (cy, s, y0, y1)):
        if abs(d) < 1e-12:
            continue
        t0, t1 = sorted(((a0 - p) / d, (a1 - p) / d))
        lo, hi = max(lo, t0), min(hi, t1)
    if not lo < hi:
        return None
    return [(cx + lo * c, cy + lo * s), (cx + hi * c, cy + hi * s)]


def band_lines(summary, xy):
    """[(segment, angle [rad], width [m])] of the measured band axes: a single band's across
    the specimen, each arm of a crossing pair's within its quadrant about the centre (the
    quadrant it was measured in, fem::measure_band_arms); [] without a band."""
    if not summary.get("band_detected"):
        return []
    x0, x1 = xy[:, 0].min(), xy[:, 0].max()
    y0, y1 = xy[:, 1].min(), xy[:, 1].max()
    mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    out = []
    for b in summary.get("band_arm_measurements") or []:
        cx, cy, a = b["center_x_m"], b["center_y_m"], math.radians(b["angle_deg"])
        box = (x0, x1, y0, y1)
        if summary.get("band_kind") != "single":
            box = (x0, mx, y0, y1) if cx < mx else (mx, x1, y0, y1)
            box = (box[0], box[1], y0, my) if cy < my else (box[0], box[1], my, y1)
        segment = clip(cx, cy, a, box)
        if segment is not None:
            out.append((segment, a, b["width_m"]))
    return out


def distance_to_bands(lines, x, y):
    """The smallest distance of (x, y) from the band axes' segments."""
    best = math.inf
    for ((xa, ya), (xb, yb)), _, _ in lines:
        dx, dy = xb - xa, yb - ya
        t = max(0., min(1., ((x - xa) * dx + (y - ya) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(x - xa - t * dx, y - ya - t * dy))
    return best


def plot_fields(directory, summary, xy, values, title, name):
    present = [f for f in FIELDS if f[0] in values]
    fig, axes = plt.subplots(1, len(present), figsize=(3.2 * len(present), 5.2))
    if len(present) == 1:
        axes = [axes]
    tri = mtri.Triangulation(xy[:, 0], xy[:, 1])
    lines = band_lines(summary, xy)
    for ax, (key, label, scale) in zip(axes, present):
        v = values[key] * scale
        c = ax.tricontourf(tri, v, levels=14, cmap="viridis")
        ax.plot(xy[:, 0], xy[:, 1], ".", color="white", markersize=2)
        fig.colorbar(c, ax=ax, shrink=0.8, label=label)
        for ((xa, ya), (xb, yb)), a, w in lines:
            ax.plot([xa, xb], [ya, yb], "r-", linewidth=1.5)
            nx, ny = -math.sin(a) * w / 2, math.cos(a) * w / 2
            for s in (-1, 1):
                ax.plot([xa + s * nx, xb + s * nx], [ya + s * ny, yb + s * ny], "r--", linewidth=0.8)
        ax.set_xlim(xy[:, 0].min(), xy[:, 0].max())
        ax.set_ylim(xy[:, 1].min(), xy[:, 1].max())
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_title(key, fontsize=9)
    axes[0].set_ylabel("y [m] (axial)")
    if summary.get("band_kind") == "single":
        band = "band %.1f deg from x, width %.1f mm (red: axis, dashed: width)" % (
            summary["band_angle_deg"], 1e3 * summary["band_width_m"])
    elif summary.get("band_detected"):
        band = ("crossing bands: %d arms at %s deg from x, mean inclination %.1f deg, mean width "
                "%.1f mm (red: axes, dashed: widths)" % (
                    summary["band_arms"],
                    ", ".join("%.0f" % b["angle_deg"] for b in summary["band_arm_measurements"]),
                    summary["band_inclination_deg"], 1e3 * summary["band_width_m"]))
    else:
        band = "no band detected: " + str(summary.get("band_reason", ""))
    fig.suptitle(title + "\n" + band, fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, name), dpi=110)
    plt.close(fig)
    return name


def plot_load_displacement(directory, summary, reference=None):
    def curve(path):
        rows = read_csv(path)
        return ([-1e3 * float(r["boundary_displacement_m"]) for r in rows],
                [-1e-3 * float(r["reaction_force_N_per_m"]) for r in rows], rows)
    u, force, rows = curve(os.path.join(directory, "load_displacement.csv"))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    if reference:
        ru, rforce, _ = curve(reference)
        ax.plot(ru, rforce, "-", color="0.6", linewidth=3, label="reference run (%s)" % reference)
    ax.plot(u, force, "o-", markersize=3, label="this run")
    k = summary.get("peak_step")
    if k:
        what = "peak" if k < len(rows) else "largest force, the last step (no peak)"
        ax.plot([u[k - 1]], [force[k - 1]], "r*", markersize=14,
                label="%s: %.2f kN/m at step %d (axial strain %.2f %%)"
                % (what, force[k - 1], k, 100 * summary["peak_axial_strain"]))
    ax.set_xlabel("platen displacement (shortening) [mm]")
    ax.set_ylabel("platen force on the specimen, compression [kN/m]")
    ax.set_title("load-displacement")
    ax.grid(True)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "band_load_displacement.png"), dpi=120)
    plt.close(fig)
    return "band_load_displacement.png"


def plot_rves(directory, summary, xy, values):
    last = {}
    for path in glob.glob(os.path.join(directory, "rve_point*_grains.csv")):
        m = re.match(r"rve_point(\d+)_(\d+)_grains\.csv$", os.path.basename(path))
        if m and (int(m.group(1)) not in last or m.group(2) > last[int(m.group(1))]):
            last[int(m.group(1))] = m.group(2)
    points = [k for k in sorted(last) if k < len(xy)]
    if len(points) < 2:
        return []
    lines = band_lines(summary, xy)
    if lines:
        dist = {k: distance_to_bands(lines, xy[k, 0], xy[k, 1]) for k in points}
        inside, outside = min(points, key=dist.get), max(points, key=dist.get)
    elif "shear_strain" in values:
        s = values["shear_strain"]
        inside, outside = max(points, key=lambda k: s[k]), min(points, key=lambda k: s[k])
    else:
        return []
    out = []
    for k, name in ((inside, "band_rve_inside.png"), (outside, "band_rve_outside.png")):
        png = plot_fedem.plot_rve_snapshot(os.path.join(directory, "rve_point%d_%s" % (k, last[k])))
        shutil.copyfile(png, os.path.join(directory, name))
        out.append("%s (point %d at x = %.4f, y = %.4f m)" % (name, k, xy[k, 0], xy[k, 1]))
    return out


def main():
    parsed = directory_and_reference(sys.argv[1:])
    if parsed is None:
        print(__doc__, file=sys.stderr)
        return 2
    directory, reference = parsed
    import h5py  # only here: plot_fedem.py imports this module without h5py

    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    if reference and not os.path.exists(reference):
        print("plot_band.py: --reference %s not found; plotted without it" % reference,
              file=sys.stderr)
        reference = None
    wrote = [plot_load_displacement(directory, summary, reference)]
    with h5py.File(os.path.join(directory, "points.h5"), "r") as h5:
        groups = sorted(g for g in h5.keys() if g.startswith("output_"))
        last = summary.get("band_output") or groups[-1]
        xy, values = read_group(h5, last)
        reference = summary.get("band_reference_output")
        if reference and reference in h5 and "shear_strain" in values:
            values["shear_strain_since_peak"] = values["shear_strain"] - h5[reference]["shear_strain"][()]
        strain = -float(summary["boundary_displacement_m"]) / summary_height(summary)
        wrote.append(plot_fields(directory, summary, xy, values,
                                 "last output (%s, axial strain %.2f %%)" % (last, 100 * strain),
                                 "band_fields_last.png"))
        k = summary.get("peak_step")
        peak = "output_%04d" % k if k else None
        if peak is not None and peak in h5:
            pxy, pvalues = read_group(h5, peak)
            wrote.append(plot_fields(directory, summary, pxy, pvalues,
                                     "peak (%s, axial strain %.2f %%); band line of the last output"
                                     % (peak, 100 * summary["peak_axial_strain"]),
                                     "band_fields_peak.png"))
        wrote += plot_rves(directory, summary, xy, values)
    print("plot_band.py: wrote " + ", ".join(wrote) + " in " + directory)
    return 0


def summary_height(summary):
    """The specimen height of the run's parameters (Geometry/Height)."""
    m = re.search(r"set\s+Height\s*=\s*([0-9.eE+-]+)", summary["provenance"]["parameters"])
    return float(m.group(1)) if m else 0.1


if __name__ == "__main__":
    sys.exit(main())
