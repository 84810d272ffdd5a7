#!/usr/bin/python3
"""Plots of a `fedem run` strip-footing result: usage plot_footing.py DIR [--reference DIR].

Reads DIR/summary.json, DIR/load_displacement.csv and, if present, DIR/points.h5 (per-point
fields of the DEM RVE material, fem/point_output.cc) and writes
  DIR/footing_load_settlement.png  mean footing pressure F / B [kPa] (compression positive)
                                   against the settlement [mm] (and s / B), with the
                                   reference run's curve beside it (--reference: the
                                   directory of a run of the same problem, e.g. full DEM);
  DIR/footing_fields.png           maps at the last output (tricontour of the material
                                   points, points dotted, the footing drawn): shear strain,
                                   p, q, void ratio, sliding fraction and, for an adaptive
                                   run, the model map (0 DEM, 1 surrogate, at the last step);
  DIR/footing_model_map.png        an adaptive run's model map at four outputs from the
                                   third to the last (where the DEM ran), with the number
                                   of surrogate points of each.
With --reference it also prints the DEM work of the run against the reference's
(summary.json: dem_steps, or rve_dem_steps) and the curve's error by scripts/compare_curves.py.
"""

import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_curves  # noqa: E402
from plot_common import directory_and_reference, read_csv  # noqa: E402

FIELDS = [("shear_strain", "shear strain [-]", 1.0),
          ("p", "p [kPa]", 1e-3),
          ("q", "q [kPa]", 1e-3),
          ("void_ratio", "void ratio e [-]", 1.0),
          ("sliding_fraction", "sliding fraction [-]", 1.0),
          ("model", "model (0 DEM, 1 surrogate)", 1.0)]


def entry(summary, name, default):
    """A number of the run's parameter file (Geometry/NAME)."""
    m = re.search(r"set\s+%s\s*=\s*([0-9.eE+-]+)" % re.escape(name),
                  summary["provenance"]["parameters"])
    return float(m.group(1)) if m else default


def layer(summary):
    """Width, height and footing width of the run's parameters [m]."""
    width = entry(summary, "Width", 1.0)
    return width, entry(summary, "Height", 1.0), entry(summary, "Footing width", 0.25 * width)


def frame(ax, summary, color):
    """The layer's extent on a map, the footing drawn on its surface."""
    width, height, b = layer(summary)
    ax.plot([0.5 * (width - b), 0.5 * (width + b)], [height, height], "-", color=color, lw=4)
    ax.set_aspect("equal")
    ax.set_xlim(0, width)
    ax.set_ylim(0, height * 1.06)
    ax.tick_params(labelsize=7)


def save(fig, directory, name, dpi=120):
    fig.tight_layout()
    path = os.path.join(directory, name)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return name


def material_number(summary, key):
    for block in (summary.get("material", {}), summary):
        if isinstance(block, dict) and key in block:
            return block[key]
    return None


def read_run(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    rows = read_csv(os.path.join(directory, "load_displacement.csv"))
    b = entry(summary, "Footing width", 1.0)
    sigma_yy = material_number(summary, "rve_initial_stress_yy_Pa") or 0.0
    settlement = [0.0] + [-1e3 * float(r["boundary_displacement_m"]) for r in rows]
    pressure = [-1e-3 * sigma_yy] + [-1e-3 * float(r["reaction_force_N_per_m"]) / b for r in rows]
    return summary, settlement, pressure, b, sigma_yy * b


def dem_steps(summary):
    for key in ("dem_steps", "rve_dem_steps"):
        x = material_number(summary, key)
        if x is not None:
            return x
    return None


def plot_curve(directory, summary, settlement, pressure, b, reference):
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    ax.plot(settlement, pressure, "o-", ms=3, label="this run (%s)" % os.path.basename(
        os.path.normpath(directory)))
    if reference:
        rs, rset, rp, _, _ = reference
        ax.plot(rset, rp, "s--", ms=3, color="0.4", label="reference (%s)" % rs)
    ax.set_xlabel("settlement [mm]")
    ax.set_ylabel("mean footing pressure F / B [kPa]")
    top = ax.secondary_xaxis("top", functions=(lambda s: 0.1 * s / b, lambda x: 10 * x * b))
    top.set_xlabel("settlement / B [%]")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return save(fig, directory, "footing_load_settlement.png", 130)


def plot_fields(directory, summary):
    import h5py

    with h5py.File(os.path.join(directory, "points.h5"), "r") as h5:
        groups = sorted(g for g in h5.keys() if g.startswith("output_"))
        xy = h5["coordinates"][()]
        g = h5[groups[-1]]
        values = {name: g[name][()] for name, _, _ in FIELDS if name in g}
        last = groups[-1]
    names = [f for f in FIELDS if f[0] in values]
    cols = 3
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 2.7 * rows), squeeze=False)
    tri = mtri.Triangulation(xy[:, 0], xy[:, 1])
    for ax, (name, label, scale) in zip(axes.flat, names):
        v = values[name] * scale
        if name == "model":
            m = ax.scatter(xy[:, 0], xy[:, 1], c=v, cmap="coolwarm", vmin=0, vmax=1, s=28,
                           marker="s")
        else:
            m = ax.tricontourf(tri, v, levels=14, cmap="viridis")
            ax.plot(xy[:, 0], xy[:, 1], ".", ms=1.5, color="k", alpha=0.4)
        fig.colorbar(m, ax=ax, shrink=0.85)
        frame(ax, summary, "r")
        ax.set_title(label, fontsize=9)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    fig.suptitle("%s, last output (%s); the footing in red" % (
        os.path.basename(os.path.normpath(directory)), last), fontsize=10)
    return save(fig, directory, "footing_fields.png")


def plot_model_maps(directory, summary):
    """The model field at four outputs; None when the run has no model field."""
    import h5py

    with h5py.File(os.path.join(directory, "points.h5"), "r") as h5:
        groups = sorted(g for g in h5.keys() if g.startswith("output_"))
        if not groups or "model" not in h5[groups[-1]]:
            return None
        xy = h5["coordinates"][()]
        chosen = groups[2:] or groups
        picks = sorted({chosen[round(k * (len(chosen) - 1) / 3)] for k in range(4)})
        models = [(g, h5[g]["model"][()]) for g in picks]
    fig, axes = plt.subplots(len(models), 1, figsize=(6.4, 1.9 * len(models)), squeeze=False)
    for ax, (g, m) in zip(axes[:, 0], models):
        ax.scatter(xy[:, 0], xy[:, 1], c=m, cmap="coolwarm", vmin=0, vmax=1, s=22, marker="s")
        frame(ax, summary, "k")
        ax.set_title("%s: %d of %d points on the surrogate (red), DEM in blue"
                     % (g, int(round(m.sum())), len(m)), fontsize=9)
    return save(fig, directory, "footing_model_map.png")


def main():
    parsed = directory_and_reference(sys.argv[1:])
    if parsed is None:
        print(__doc__, file=sys.stderr)
        return 2
    directory, reference_dir = parsed
    summary, settlement, pressure, b, f0 = read_run(directory)
    reference = None
    if reference_dir:
        rsummary, rset, rp, _, _ = read_run(reference_dir)
        reference = (os.path.basename(os.path.normpath(reference_dir)), rset, rp, None, None)
    wrote = [plot_curve(directory, summary, settlement, pressure, b, reference)]
    if os.path.exists(os.path.join(directory, "points.h5")):
        try:
            import h5py  # noqa: F401
        except ImportError:
            print("plot_footing.py: h5py not found; no field maps", file=sys.stderr)
        else:
            wrote.append(plot_fields(directory, summary))
            maps = plot_model_maps(directory, summary)
            if maps:
                wrote.append(maps)
    print("plot_footing.py: wrote " + ", ".join(wrote) + " in " + directory)
    if reference_dir:
        run_steps, ref_steps = dem_steps(summary), dem_steps(rsummary)
        if run_steps and ref_steps:
            print("DEM steps: %.4g against the reference's %.4g (%.2fx less)"
                  % (run_steps, ref_steps, ref_steps / run_steps))
        errors = compare_curves.compare(os.path.join(directory, "load_displacement.csv"),
                                        os.path.join(reference_dir, "load_displacement.csv"), f0)
        print("curve against the reference: " + json.dumps(errors))
    return 0


if __name__ == "__main__":
    sys.exit(main())
