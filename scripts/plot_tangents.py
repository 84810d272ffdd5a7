#!/usr/bin/python3
"""Plot of `fedem compare-tangents`: DIR/summary.json -> DIR/tangents.png.

Left: strain response envelopes (de, dgamma) per unit |dsigma| of every operator for the
loading directions theta of (dp, dq) (compression positive, 1 = axial = y, MODEL.md §0, §7).
Middle: the 3x3 Voigt tangents side by side [MPa]. Right: Newton iterations of the FE
problem per tangent and the relative Frobenius differences of the DEM tangents.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    rows = s["direction_response"]
    ds = s["direction_stress_increment_Pa"]
    names = [k for k in rows[0] if k not in ("theta_deg", "dp_Pa", "dq_Pa")]
    styles = {"probe": "C0-", "condensed": "C1-", "elastic": "C2--", "condensed_elastic": "C3--",
              "elastoplastic": "k-", "hypoplastic": "k:"}

    fig, ax = plt.subplots(1, 3, figsize=(18, 5.5))
    for name in names:
        de = [r[name][0] / ds * 1e9 for r in rows if r[name][0] is not None]
        dg = [r[name][1] / ds * 1e9 for r in rows if r[name][1] is not None]
        if de:
            ax[0].plot(de + de[:1], dg + dg[:1], styles.get(name, "-"), label=name)
    ax[0].axhline(0, color="0.8", lw=0.5)
    ax[0].axvline(0, color="0.8", lw=0.5)
    ax[0].set_xlabel("de / |dσ| [1/GPa]")
    ax[0].set_ylabel("dγ / |dσ| [1/GPa]")
    ax[0].set_aspect("equal", adjustable="datalim")
    ax[0].set_title("strain response to (dp, dq) = |dσ|(cos θ, sin θ)")
    ax[0].legend(fontsize=8)

    tangents = s["tangents"]
    keys = [k for k in ("probe", "condensed", "elastic", "condensed_elastic") if k in tangents]
    table = [[tangents[k][r][c] / 1e6 for k in keys for c in range(3)] for r in range(3)]
    ax[1].axis("off")
    cell_text = [["%.2f" % v for v in row] for row in table]
    short = {"probe": "P", "condensed": "C", "elastic": "E", "condensed_elastic": "C∞"}
    col_labels = ["%s %s" % (short[k], c) for k in keys for c in ("εxx", "εyy", "γxy")]
    t = ax[1].table(cellText=cell_text, colLabels=col_labels, rowLabels=["σxx", "σyy", "σxy"],
                    loc="center")
    t.auto_set_font_size(False)
    t.set_fontsize(6)
    t.scale(1.0, 1.6)
    ax[1].set_title("Voigt tangents [MPa]: P probe, C condensed, E elastic (probe, μ = ∞),\n"
                    "C∞ condensed with μ = ∞", fontsize=9)

    newton = {k: v for k, v in s["newton_iterations"].items() if v is not None}
    labels = list(newton) + list(s["frobenius_differences"])
    values = list(newton.values())
    ax[2].bar(range(len(newton)), values, color="C0", label="Newton iterations (left axis)")
    ax2 = ax[2].twinx()
    fro = list(s["frobenius_differences"].values())
    ax2.bar([len(newton) + k for k in range(len(fro))], fro, color="C1",
            label="relative Frobenius difference (right axis)")
    ax[2].set_xticks(range(len(labels)))
    ax[2].set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
    ax[2].set_ylabel("Newton iterations")
    ax2.set_ylabel("‖A − B‖F / ‖B‖F")
    ax[2].set_title("FE Newton iterations and tangent differences")
    st = s["state"]
    fig.suptitle("RVE %dx%d, seed %d, p = %.0f Pa, q = %.0f Pa" %
                 (st["cells"], st["cells"], st["seed"], st["p_Pa"], st["q_Pa"]))
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "tangents.png"), dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_tangents.py DIR")
    main(sys.argv[1])
