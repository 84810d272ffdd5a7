#!/usr/bin/python3
"""Plots of `rve response` (MODEL.md §7, TARGETS.md E2-E4): phi and psi vs q/p with the
linear fits, and E, nu, alpha vs q/p, one curve per pressure. Usage: plot_response.py DIR
(reads DIR/summary.json, writes DIR/flow_rule.png and DIR/elastic.png)."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def val(x):
    return float("nan") if x is None else x


def main(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        s = json.load(f)
    states = s["states"]
    pressures = sorted({st["p_Pa"] for st in states})

    def series(p, key, resolved_only=False):
        rows = sorted((st for st in states if st["p_Pa"] == p and
                       (not resolved_only or st.get("plastic_envelope_resolved", True))),
                      key=lambda st: st["q_over_p"])
        return [st["q_over_p"] for st in rows], [val(st[key]) for st in rows]

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for p in pressures:
        x, y = series(p, "yield_direction_deg", True)
        ax.plot(x, y, "o", label="φ, p = %.0f kPa" % (p / 1e3))
        x, y = series(p, "flow_direction_deg", True)
        ax.plot(x, y, "s", mfc="none", label="ψ, p = %.0f kPa" % (p / 1e3))
    fit = s["flow_rule_fit"]
    xs = [min(st["q_over_p"] for st in states), max(st["q_over_p"] for st in states)]
    if fit["phi0_deg"] is not None:
        ax.plot(xs, [fit["phi0_deg"] + fit["phi1_deg"] * x for x in xs], "-",
                label="φ = %.1f° + %.1f° q/p" % (fit["phi0_deg"], fit["phi1_deg"]))
        ax.plot(xs, [fit["psi0_deg"] + fit["psi1_deg"] * x for x in xs], "--",
                label="ψ = %.1f° + %.1f° q/p" % (fit["psi0_deg"], fit["psi1_deg"]))
    ax.axhline(90, color="0.7", lw=0.6)
    ax.set_xlabel("q/p")
    ax.set_ylabel("direction [deg]")
    ax.set_title("flow rule (states with a resolved plastic envelope)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "flow_rule.png"), dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, key, label, scale in ((axes[0], "E_Pa", "E [MPa]", 1e-6), (axes[1], "nu", "ν", 1.0),
                                  (axes[2], "alpha", "α", 1.0)):
        for p in pressures:
            x, y = series(p, key)
            ax.plot(x, [v * scale for v in y], "o-", label="p = %.0f kPa" % (p / 1e3))
        ax.set_xlabel("q/p")
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
    fig.suptitle("elastic constants of the elastic envelopes (periodic cell strain)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "elastic.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
