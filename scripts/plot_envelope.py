#!/usr/bin/python3
"""Plots of `rve envelope` (MODEL.md §7): the strain, elastic and plastic envelopes in the
(de, dgamma) plane with the two fitted laws of fits.csv, and the second-order work d2W
(measured and model) as a polar plot. Usage: plot_envelope.py DIR (reads DIR/envelope.csv,
DIR/fits.csv, DIR/summary.json; writes DIR/envelope.png and DIR/d2w.png)."""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_common import read_csv  # noqa: E402


def num(x):
    return float(x) if x not in ("", None) else float("nan")


def val(x):
    """A JSON number or null (NaN)."""
    return float("nan") if x is None else x


def elastoplastic(law, dsigma, theta):
    e, nu, alpha = num(law["E_Pa"]), num(law["nu"]), num(law["alpha"])
    phi, psi, h = math.radians(num(law["phi_deg"])), math.radians(num(law["psi_deg"])), num(law["h_Pa"])
    dp, dq = dsigma * math.cos(theta), dsigma * math.sin(theta)
    de = 2 / e * ((1 - nu) * dp - alpha * dq)
    dg = 2 / e * (-alpha * dp + (1 + nu) * dq)
    w = max(math.cos(theta - phi), 0.0) * dsigma / h
    return de + w * math.cos(psi), dg + w * math.sin(psi)


def hypoplastic(law, dsigma, theta):
    dp, dq = dsigma * math.cos(theta), dsigma * math.sin(theta)
    m11, m12, m21, m22 = (num(law[k]) for k in ("M11", "M12", "M21", "M22"))
    m1, m2 = num(law["m1"]), num(law["m2"])
    return m11 * dp + m12 * dq + m1 * dsigma, m21 * dp + m22 * dq + m2 * dsigma


def main(directory):
    rows = read_csv(os.path.join(directory, "envelope.csv"))
    laws = {r["law"]: r for r in read_csv(os.path.join(directory, "fits.csv"))}
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    dsigma = summary["dsigma_Pa"]
    first = rows[0]["seed"] if rows else None
    rows = [r for r in rows if r["seed"] == first]
    grid = [2 * math.pi * k / 720 for k in range(721)]

    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    ax = axes[0]
    ax.plot([num(r["de"]) for r in rows], [num(r["dgamma"]) for r in rows], "o", ms=4,
            label="total dε (probes)")
    ax.plot([num(r["de_e"]) for r in rows], [num(r["dgamma_e"]) for r in rows], "s", ms=3,
            mfc="none", label="elastic dεᵉ = dε − dεᵖ")
    if all(r["de_mu_inf"] for r in rows):
        ax.plot([num(r["de_mu_inf"]) for r in rows], [num(r["dgamma_mu_inf"]) for r in rows],
                "x", ms=4, label="μ = ∞ probes")
    if "elastoplastic" in laws:
        pts = [elastoplastic(laws["elastoplastic"], dsigma, t) for t in grid]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", lw=1.2,
                label="elasto-plastic fit (two half ellipses)")
    if "hypoplastic" in laws:
        pts = [hypoplastic(laws["hypoplastic"], dsigma, t) for t in grid]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "--", lw=1.2,
                label="hypoplastic fit (one ellipse)")
    ax.set_xlabel("de (compression > 0)")
    ax.set_ylabel("dγ")
    ax.set_aspect("equal", adjustable="datalim")
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    ax.set_title("strain and elastic envelopes, |dσ| = %.3g Pa" % dsigma)
    ax.legend(fontsize=7, loc="best")

    ax = axes[1]
    ax.plot([num(r["de_p"]) for r in rows], [num(r["dgamma_p"]) for r in rows], "o-", ms=4,
            label="plastic dεᵖ (probes)")
    phi = math.radians(val(summary["yield_direction_deg"]))
    psi = math.radians(val(summary["flow_direction_deg"]))
    h = val(summary["plastic_modulus_Pa"])
    if all(v == v for v in (phi, psi, h)):
        pts = [max(math.cos(t - phi), 0.0) * dsigma / h for t in grid]
        ax.plot([w * math.cos(psi) for w in pts], [w * math.sin(psi) for w in pts], "-",
                label="fitted flow rule ⟨cos(θ−φ)⟩ψ̂|dσ|/h")
    ax.set_xlabel("deᵖ")
    ax.set_ylabel("dγᵖ")
    ax.set_aspect("equal", adjustable="datalim")
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    ax.set_title("plastic envelope: φ = %.1f°, ψ = %.1f°" %
                 (val(summary["yield_direction_deg"]), val(summary["flow_direction_deg"])))
    ax.legend(fontsize=7, loc="best")
    fig.suptitle("envelope at p = %.0f kPa, q = %.0f kPa (%s)" %
                 (summary["p_Pa"] / 1e3, summary["q_Pa"] / 1e3, summary["strain_measure"]),
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "envelope.png"), dpi=120)
    plt.close(fig)

    d2w = summary["d2W"]
    if d2w and any(val(x["measured"]) == val(x["measured"]) for x in d2w):
        theta = [math.radians(x["theta_deg"]) for x in d2w] + [math.radians(d2w[0]["theta_deg"])]
        meas = [val(x["measured"]) for x in d2w + d2w[:1]]
        model = [val(x["model"]) for x in d2w + d2w[:1]]
        fig = plt.figure(figsize=(5.5, 5.5))
        ax = fig.add_subplot(projection="polar")
        ax.plot(theta, meas, "o-", ms=3, label="measured dσ·dε/|dσ|²")
        ax.plot(theta, model, "--", label="model R(θ) + ⟨cos(θ−φ)⟩cos(θ−ψ)/h")
        values = [v for v in meas + model if v == v]
        lo = min(0.0, min(values))
        ax.set_rlim(lo * 1.1, max(values) * 1.1)
        ax.set_title("second-order work [1/Pa], d2W_min = %.3g" % summary["d2W_min"], fontsize=9)
        ax.legend(fontsize=7, loc="lower left")
        fig.tight_layout()
        fig.savefig(os.path.join(directory, "d2w.png"), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
