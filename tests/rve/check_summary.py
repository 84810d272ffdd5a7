#!/usr/bin/env python3
"""Checks the outputs of the `rve` smoke runs of tests/rve/CMakeLists.txt by VALUE.

    python3 check_summary.py KIND DIR

KIND is the command (envelope, response, stability, superposition, yield-probe,
strain-path, and reproduce-reduced / reproduce-quick for the two runs of `rve reproduce`)
run with the arguments of its ctest entry; DIR its --out directory. Every
check: status ok, every number of summary.json and of the CSV files finite (JsonWriter
writes NaN as null: a null is accepted only where named below), and the measured values of
those fixed seeds within bands. The runs are deterministic (bit-identical for any thread
count), so the bands do not cover noise: they are a few per cent wide so that a change of
the numerics that keeps the physics (a tolerance, a ramp) passes and a wrong factor, sign
or dropped term does not. Values measured 2026-12-17 (Release, this repository's
defaults) are given as MEASURED next to each band.

Exit code 0 when every check passes; otherwise 1 with one line per failed check.
"""

import csv
import json
import math
import sys
from pathlib import Path

failures = []


def fail(msg):
    failures.append(msg)


def check(cond, msg):
    if not cond:
        fail(msg)
    return cond


def is_num(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def load_json(path):
    # NaN / Infinity literals are not JSON; reject them instead of letting Python read them.
    def bad(token):
        raise ValueError("non-finite literal %s" % token)

    with open(path) as f:
        return json.load(f, parse_constant=bad)


def finite_everywhere(x, where, allowed_null=()):
    """Every number finite; null only at the paths in allowed_null (fnmatch-free: exact
    paths, with [*] for any list index)."""
    def walk(v, path, pattern):
        if isinstance(v, dict):
            for k, w in v.items():
                walk(w, path + "." + k, pattern + "." + k)
        elif isinstance(v, list):
            for i, w in enumerate(v):
                walk(w, "%s[%d]" % (path, i), pattern + "[*]")
        elif v is None:
            check(pattern in allowed_null, "%s: %s is null (NaN)" % (where, path))
        elif is_num(v):
            check(math.isfinite(v), "%s: %s = %r is not finite" % (where, path, v))

    walk(x, "", "")


def get(s, path):
    """s at a dotted path with [i] indices, e.g. 'states[1].E_Pa'; None when absent."""
    cur = s
    for part in path.replace("]", "").replace("[", ".").split("."):
        if part == "":
            continue
        try:
            cur = cur[int(part)] if isinstance(cur, list) else cur[part]
        except (KeyError, IndexError, ValueError, TypeError):
            return None
    return cur


def band(s, path, lo, hi, why):
    """The number at `path` lies in [lo, hi]; `why` says where the band comes from."""
    v = get(s, path)
    if not is_num(v) or not math.isfinite(v):
        return fail("%s = %r: not a finite number (band [%g, %g]; %s)" % (path, v, lo, hi, why))
    check(lo <= v <= hi, "%s = %.6g outside [%g, %g] (%s)" % (path, v, lo, hi, why))


def near(s, path, measured, rel, why=""):
    """Within ±rel (relative) of the measured value."""
    lo, hi = sorted((measured * (1 - rel), measured * (1 + rel)))
    band(s, path, lo, hi, "MEASURED %.6g ± %g %%%s" % (measured, 100 * rel, "; " + why if why else ""))


def within(s, path, measured, abs_tol, why=""):
    """Within ±abs_tol of the measured value."""
    band(s, path, measured - abs_tol, measured + abs_tol,
         "MEASURED %.6g ± %g%s" % (measured, abs_tol, "; " + why if why else ""))


def equal(s, path, value):
    v = get(s, path)
    check(v == value, "%s = %r, expected %r" % (path, v, value))


def read_csv(path, header):
    """Rows (dicts) of a CSV with '#' comment lines; the header must equal `header`; every
    non-empty field of a numeric column finite."""
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.reader(lines))
    if not check(rows and rows[0] == header, "%s: header %r, expected %r"
                 % (path.name, rows[0] if rows else None, header)):
        return []
    out = []
    for r in rows[1:]:
        check(len(r) == len(header), "%s: row %r has %d fields" % (path.name, r, len(r)))
        d = dict(zip(header, r))
        for k, v in d.items():
            try:
                x = float(v)
            except ValueError:
                continue
            check(math.isfinite(x), "%s: %s = %s not finite" % (path.name, k, v))
        out.append(d)
    return out


def common(s, program):
    equal(s, "program", program)
    equal(s, "status", "ok")
    quasi_static(s, "")


def quasi_static(s, prefix):
    band(s, prefix + "quasi_static_change", 0, 0.05, "MODEL.md §4: halving the rate changes < 5 %")


def d2w_positive(s, path, n):
    """n directions of second-order work, all measured > 0 (stable below failure), and the
    fitted law within 10 % of each measurement."""
    d2w = get(s, path) or []
    check(len(d2w) == n, "%s: %d directions, expected %d" % (path, len(d2w), n))
    for i, d in enumerate(d2w):
        m, f = d.get("measured"), d.get("model")
        if check(is_num(m) and m > 0, "%s[%d].measured = %r: d2W not > 0 below failure"
                 % (path, i, m)):
            check(is_num(f) and abs(f - m) <= 0.1 * m,
                  "%s[%d]: model %r vs measured %r differ by more than 10 %%" % (path, i, f, m))


def sliding_and_fabric(s, prefix):
    band(s, prefix + "sliding_fraction", 0, 1, "a fraction")
    equal(s, prefix + "fabric.a0", 1)
    for k in ("a1", "a2", "c1", "c2"):
        band(s, prefix + "fabric." + k, -1, 1, "fabric coefficients of a fraction lie in [-1, 1]")
    # c0 of the sliding fabric is the sliding fraction itself
    check(get(s, prefix + "fabric.c0") == get(s, prefix + "sliding_fraction"),
          "%sfabric.c0 != sliding_fraction" % prefix)


# ---------------------------------------------------------------------------------------
def envelope(d):
    # --cells 5 --directions 8 --qs-directions 2: one 25-grain perfect packing at σ1 = 200,
    # σ2 = 120 kPa.
    s = load_json(d / "summary.json")
    finite_everywhere(s, "summary.json", {".path_quasi_static_change"})  # no --path-check
    common(s, "rve envelope")
    equal(s, "per_sample[0].status", "ok")
    equal(s, "samples", 1)
    equal(s, "dsigma_Pa", 16)
    near(s, "E_Pa", 217.31e6, 0.05)
    within(s, "nu", 0.2636, 0.015, "README: ν ≈ 0.26–0.28 of the contact law")
    band(s, "alpha", -0.03, 0.03, "MEASURED 0.0166; TARGETS E2: |α| < 0.03 below q/p = 0.4")
    within(s, "yield_direction_deg", 93.57, 3)
    within(s, "flow_direction_deg", 88.14, 3)
    check(get(s, "yield_direction_deg") > get(s, "flow_direction_deg"),
          "non-associated flow: ψ < φ expected (MEASURED φ − ψ = 5.4°)")
    near(s, "plastic_modulus_Pa", 3.356e9, 0.25, "a plastic modulus from 8 directions")
    d2w_positive(s, "d2W", 8)
    thetas = [x.get("theta_deg") for x in get(s, "d2W") or []]
    check(thetas == [45 * i for i in range(8)], "d2W directions %r" % thetas)
    measured = [x["measured"] for x in get(s, "d2W") or [] if is_num(x.get("measured"))]
    if measured:
        check(get(s, "d2W_min") == min(measured), "d2W_min is not the smallest measured d2W")
    near(s, "d2W_min", 6.834e-9, 0.05, "≈ 1/E' of the stiffest direction")
    equal(s, "unstable_directions_deg", [])
    within(s, "sliding_fraction", 0.0667, 0.05, "1 of 15 contacts sliding")
    sliding_and_fabric(s, "")
    for k in ("fit_residual_elastoplastic", "fit_residual_hypoplastic"):
        band(s, k, 0, 0.01, "MEASURED 0.0023 / 0.0027: both laws fit the 8 directions")
    band(s, "direct_check.E_relative_difference", 0, 0.05, "MEASURED 0.005; Fourier vs direct")
    band(s, "elastic_check.compliance_relative_difference", 0, 0.05, "MEASURED 0.011")
    fits = read_csv(d / "fits.csv", ["law", "E_Pa", "nu", "alpha", "phi_deg", "psi_deg", "h_Pa",
                                     "M11", "M12", "M21", "M22", "m1", "m2", "residual"])
    laws = [r["law"] for r in fits]
    check(laws == ["elastoplastic", "hypoplastic"], "fits.csv laws %r" % laws)
    for r in fits:
        if r["law"] == "elastoplastic":
            near({"E": float(r["E_Pa"] or "nan")}, "E", 214.55e6, 0.05, "fits.csv")
        check(float(r["residual"] or "nan") == get(s, "fit_residual_" + r["law"]),
              "fits.csv residual of %s differs from summary.json" % r["law"])


def response(d):
    # --cells 4 --pressures 160e3 --ratios 0,0.3 --directions 6 --qs-directions 1
    s = load_json(d / "summary.json")
    # One resolved state only: the flow-rule line (2 parameters) is undetermined.
    undetermined = {".flow_rule_fit." + k for k in
                    ("phi0_deg", "phi1_deg", "psi0_deg", "psi1_deg", "psi_crosses_90_at_q_over_p")}
    undetermined |= {".psi_crossing_90[*].q_over_p"}
    undetermined |= {".states[*]" + p + ".elastic_check." + k
                     for p in ("", ".per_sample[*]")
                     for k in ("E_Pa", "nu", "alpha", "compliance_relative_difference")}
    finite_everywhere(s, "summary.json", undetermined)
    equal(s, "program", "rve response")
    equal(s, "status", "ok")
    equal(s, "failed_states", 0)
    equal(s, "flow_rule_fit.states_used", 1)
    for k in ("phi0_deg", "phi1_deg", "psi0_deg", "psi1_deg"):
        check(k in (get(s, "flow_rule_fit") or {}) and get(s, "flow_rule_fit." + k) is None,
              "flow_rule_fit.%s: present and null expected from one resolved state" % k)
    states = get(s, "states") or []
    check([(x.get("p_Pa"), x.get("q_over_p")) for x in states] == [(160000, 0), (160000, 0.3)],
          "states %r" % [(x.get("p_Pa"), x.get("q_over_p")) for x in states])
    expected = {  # q/p: E, ν, α, resolved, φ, ψ (MEASURED)
        0: (221.14e6, 0.2551, 0.0328, False, None, None),
        0.3: (221.44e6, 0.2541, 0.0331, True, 102.60, 91.95),
    }
    for i, x in enumerate(states):
        if x.get("q_over_p") not in expected:
            continue
        e, nu, alpha, resolved, phi, psi = expected[x["q_over_p"]]
        p = "states[%d]." % i
        equal(s, p + "status", "ok")
        equal(s, p + "samples_ok", 1)
        quasi_static(s, p)
        near(s, p + "E_Pa", e, 0.05)
        within(s, p + "nu", nu, 0.015)
        within(s, p + "alpha", alpha, 0.01)
        equal(s, p + "plastic_envelope_resolved", resolved)
        if resolved:
            within(s, p + "yield_direction_deg", phi, 3)
            within(s, p + "flow_direction_deg", psi, 3)
            check(get(s, p + "yield_direction_deg") > get(s, p + "flow_direction_deg"),
                  p + ": ψ < φ expected (non-associated)")
        band(s, p + "plastic_modulus_Pa", 0, math.inf, "h > 0 below failure")
        d2w_positive(s, p + "d2W", 6)
        equal(s, p + "unstable_directions_deg", [])
        sliding_and_fabric(s, p)
        band(s, p + "direct_check.E_relative_difference", 0, 0.08, "MEASURED 0.035, 0.051")
        equal(s, p + "per_sample[0].E_Pa", x.get("E_Pa"))
    if len(states) == 2:
        check(states[1]["sliding_fraction"] > states[0]["sliding_fraction"],
              "more contacts slide nearer failure (MEASURED 0.021 at q = 0, 0.083 at 0.3)")
    table = read_csv(d / "table.csv", ["p_Pa", "q_over_p", "E_Pa", "nu", "alpha", "phi_deg",
                                       "psi_deg", "h_Pa", "d2W_min",
                                       "fit_residual_elastoplastic", "fit_residual_hypoplastic",
                                       "sliding_fraction", "coulomb_limit_fraction"])
    check(len(table) == 2, "table.csv: %d rows, expected 2" % len(table))
    for r, x in zip(table, states):
        check(float(r["p_Pa"]) == 160000, "table.csv p_Pa %s" % r["p_Pa"])
        check(abs(float(r["E_Pa"]) - x["E_Pa"]) <= 1e-9 * x["E_Pa"],
              "table.csv E_Pa %s differs from summary.json %r" % (r["E_Pa"], x["E_Pa"]))


def stability(d):
    # --cells 4 --pressures 160e3,320e3 --start-ratio 0.3 --ratio-step 0.3 --bisections 1
    # --map-ratios 0.1: stable at 0.3, 0.6, unstable at 0.9, one bisection → 0.75.
    s = load_json(d / "summary.json")
    finite_everywhere(s, "summary.json")
    common(s, "rve stability")
    pts = get(s, "failure_points") or []
    check([x.get("p_Pa") for x in pts] == [160000, 320000], "failure points %r" % pts)
    for i, x in enumerate(pts):
        p = "failure_points[%d]." % i
        equal(s, p + "stable_q_over_p", 0.6)
        equal(s, p + "unstable_q_over_p", 0.75)
        within(s, p + "q_max_Pa", 0.6 * x["p_Pa"], 1, "q_max = stable q/p × p")
    within(s, "failure_line.qc_Pa", 96000, 100, "the line through the two failure points")
    within(s, "failure_line.beta", 1.0, 0.01, "the perfect packing is scale-free")
    equal(s, "failure_line.p_ref_Pa", 160000)
    states = get(s, "states") or []
    check(len(states) == 2, "d2W map: %d states, expected 2" % len(states))
    for i, x in enumerate(states):
        p = "states[%d]." % i
        equal(s, p + "status", "ok")
        equal(s, p + "q_over_p", 0.1)
        near(s, p + "d2W_min", 6.78e-9, 0.05, "d2W > 0 far below failure")
        equal(s, p + "unstable_directions_deg", [])
    trials = read_csv(d / "trials.csv",
                      ["p_Pa", "q_over_p", "stable", "steps", "axial_strain", "half_rate"])
    for r in trials:
        q = float(r["q_over_p"])
        check(r["stable"] == ("1" if q < 0.7 else "0"),
              "trials.csv: p %s, q/p %s stable = %s" % (r["p_Pa"], r["q_over_p"], r["stable"]))
    read_csv(d / "d2w_map.csv", ["p_Pa", "q_over_p", "theta_deg", "d2W_measured", "d2W_model"])


def superposition(d):
    # --cells 4 --steps 0.4,0.2 --strain-rate 0.05: p0 = 640 kPa, q_end = 0.4 p0
    s = load_json(d / "summary.json")
    finite_everywhere(s, "summary.json")
    common(s, "rve superposition")
    equal(s, "p0_Pa", 640000)
    equal(s, "q_end_over_p0", 0.4)
    steps = get(s, "steps") or []
    check([x.get("dsigma_over_p0") for x in steps] == [0.4, 0.2], "steps %r" % steps)
    # MEASURED Δε: 2.85e-5 at 0.4, 1.53e-3 at 0.2. The small value at 0.4 is how
    # lab/superposition.cc deviation() measures (documented: at the stair points only): the
    # point after the Δp step lies beyond the proportional path's e and is skipped, the end
    # point meets that path by construction. Compared along the stair's segments it would be
    # ≈ 2.9e-3 (a slope > 0, as the thesis expects); if deviation() changes, re-measure.
    band(s, "steps[0].delta_eps", 0, 1e-4, "MEASURED 2.85e-5")
    near(s, "steps[1].delta_eps", 1.529e-3, 0.1)
    if len(steps) == 2 and all(is_num(x.get("delta_eps")) for x in steps):
        x0, x1 = 0.4, 0.2
        y0, y1 = steps[0]["delta_eps"], steps[1]["delta_eps"]
        slope = (y1 - y0) / (x1 - x0)
        within(s, "fit.slope", slope, 1e-9 + 1e-6 * abs(slope), "the line through both points")
        within(s, "fit.intercept", y0 - slope * x0, 1e-9, "the line through both points")
    rows = read_csv(d / "paths.csv", ["path", "dsigma_over_p0", "e", "gamma", "q_Pa"])
    prop = [r for r in rows if r["path"] == "proportional"]
    check(len(prop) > 10, "paths.csv: %d proportional points" % len(prop))
    for ds in ("0.4", "0.2"):
        stair = [r for r in rows if r["path"] == "stair" and r["dsigma_over_p0"] == ds]
        if not check(stair, "paths.csv: no stair path %s" % ds) or not prop:
            continue
        end, pend = stair[-1], prop[-1]
        check(abs(float(end["q_Pa"]) - 256000) < 1, "stair %s ends at q %s" % (ds, end["q_Pa"]))
        # both paths end at σ1 = p0 + 2 q_end, σ2 = p0: the strains agree within 5 %
        for k in ("e", "gamma"):
            a, b = float(end[k]), float(pend[k])
            check(abs(a - b) <= 0.05 * abs(b),
                  "stair %s ends at %s = %g, the proportional path at %g" % (ds, k, a, b))


def yield_probe(d):
    # --cells 4 --directions 3 --increments 4: unloaded to 2 stress steps below (p, q), then
    # reloaded 4 steps in 3 directions; none reaches the 5 % compliance jump.
    s = load_json(d / "summary.json")
    finite_everywhere(s, "summary.json", {".yield_points[*].yield_p_Pa", ".yield_points[*].yield_q_Pa"})
    common(s, "rve yield-probe")
    equal(s, "p_Pa", 160000)
    equal(s, "q_Pa", 40000)
    check(get(s, "unloaded_p_Pa") < 160000 and get(s, "unloaded_q_Pa") < 40000,
          "the unloaded state lies inside (p, q)")
    within(s, "unloaded_p_Pa", 148686.3, 1)
    within(s, "unloaded_q_Pa", 28686.3, 1)
    pts = get(s, "yield_points") or []
    check([x.get("theta_deg") for x in pts] == [0, 120, 240], "directions %r" % pts)
    measured = {0: 6.801e-9, 120: 1.0673e-8, 240: 1.0331e-8}
    for i, x in enumerate(pts):
        p = "yield_points[%d]." % i
        equal(s, p + "yielded", False)
        near(s, p + "initial_compliance_per_Pa", measured.get(x.get("theta_deg"), 0), 0.05)
        c0, c1 = x.get("initial_compliance_per_Pa"), x.get("max_compliance_per_Pa")
        if is_num(c0) and is_num(c1):
            check(c0 <= c1 < get(s, "jump") * c0,
                  p + ": max compliance %g not in [initial, jump × initial) of an unyielded "
                      "direction (initial %g)" % (c1, c0))
    rows = read_csv(d / "reload.csv",
                    ["theta_deg", "step", "p_Pa", "q_Pa", "e", "gamma", "compliance_per_Pa"])
    check(len(rows) == 12, "reload.csv: %d rows, expected 3 directions × 4 steps" % len(rows))
    for r in rows:
        check(float(r["compliance_per_Pa"]) > 0, "reload.csv: compliance %s" % r["compliance_per_Pa"])


def strain_path(d):
    # --cells 5 --path "0,-1e-4,0;0,-2e-4,0" --tangent (tension positive)
    s = load_json(d / "summary.json")
    finite_everywhere(s, "summary.json")
    equal(s, "program", "rve strain-path")
    equal(s, "status", "ok")
    equal(s, "n_grains", 25)
    within(s, "void_ratio", 0.1771, 0.005, "MEASURED; README: e ≈ 0.19 ± 0.01 at 10×10")
    # prepared to p0 within the preparation's tolerance, 1 % of 1.6 kPa
    for k, target in enumerate((-160000, -160000, 0)):
        within(s, "initial_stress_Pa[%d]" % k, target, 16, "the preparation's tolerance")
    pts = get(s, "points") or []
    check(len(pts) == 2, "%d points, expected 2" % len(pts))
    stress = {0: (-160864.3, -161678.2, 351.9), 1: (-161832.1, -163186.3, 563.6)}
    tangent_diag = {0: (36.00e6, 25.06e6, 15.20e6), 1: (33.75e6, 25.47e6, 16.12e6)}
    for i in range(min(2, len(pts))):
        p = "points[%d]." % i
        equal(s, p + "status", "ok")
        equal(s, p + "tangent_status", "ok")
        equal(s, p + "strain", [0, -1e-4 * (i + 1), 0])
        # compression along y: σyy falls (more compressive) by ≈ 1.5 kPa per 1e-4
        for k in range(3):
            within(s, p + "stress_Pa[%d]" % k, stress[i][k], 150, "≈ 10 % of the change")
        for k in range(3):
            near(s, p + "tangent_Pa[%d][%d]" % (k, k), tangent_diag[i][k], 0.1)
    if len(pts) == 2:
        check(pts[1]["stress_Pa"][1] < pts[0]["stress_Pa"][1] < get(s, "initial_stress_Pa[1]"),
              "σyy falls monotonically under the axial compression")
    rows = read_csv(d / "history.csv",
                    ["point", "exx", "eyy", "gxy", "sxx", "syy", "sxy", "steps", "status"])
    check([r["status"] for r in rows] == ["ok", "ok"], "history.csv statuses")


# ---------------------------------------------------------------------------------------
# rve reproduce: summary.json of the report (lab/reproduce.h write_reproduce_report).
ROWS = ["V1", "B1", "B2", "B3", "B4", "B5", "E1", "E2", "E3", "E4", "E5", "C1"]
VERDICTS = {"PASS", "MISS", "INCONCLUSIVE"}
# our periodic cell beside the envelope rows, in "variant_rows" (never in "rows")
VARIANT_STAGE_OF = {"E1-periodic": "envelope_periodic", "E2-periodic": "response_periodic",
                    "E3-periodic": "response_periodic", "E4-periodic": "response_periodic",
                    "E5-periodic": "response_periodic"}
STAGE_OF = {"V1": "voronoi", "B1": "biaxial", "B2": "biaxial", "B3": "biaxial",
            "B4": "critical", "B5": "biaxial", "E1": "envelope", "E2": "response", "E3": "response",
            "E4": "response", "E5": "response", "C1": "cyclic"}


def judge(item):
    """The pass rule of TARGETS.md (lab/experiment.h judge()), recomputed from the reported
    mean, se, n and band (a null band end is infinite)."""
    lo = -math.inf if item["band_lo"] is None else item["band_lo"]
    hi = math.inf if item["band_hi"] is None else item["band_hi"]
    m, se, n = item["mean"], item["se"], item["n"]
    if n < 5 or m is None or se is None:
        return "INCONCLUSIVE"
    if se > 0.5 * (hi - lo):
        return "INCONCLUSIVE"
    return "PASS" if lo <= m <= hi else "MISS"


def reproduce_rows(d, run_stages, not_quasi_static=(), failing=()):
    """Generic checks of a report whose stages `run_stages` ran: every row of TARGETS.md in
    order, verdicts of the allowed kinds and equal to the pass rule and the row combination,
    numbers finite, the rows of stages not run without items and with a note saying so.
    Rows in `not_quasi_static` may fail their stage's quasi-static check. Returns {id: row}."""
    s = load_json(d / "summary.json")
    # a null is an infinite band end, or the mean / se of an item without values
    finite_everywhere(s, "summary.json", {".%s[*].items[*].%s" % (r, k)
                                          for r in ("rows", "variant_rows")
                                          for k in ("band_lo", "band_hi", "mean", "se")})
    equal(s, "program", "rve reproduce")
    rows = get(s, "rows") or []
    check([r.get("id") for r in rows] == ROWS, "rows %r, expected %r" % ([r.get("id") for r in rows], ROWS))
    stages = {x.get("name"): x for x in get(s, "stages") or []}
    for name in run_stages:
        x = stages.get(name, {})
        expected = 1 if name in failing else 0  # 1: some states failed, named in its summary
        check(x.get("exit_code") == expected, "stage %s: exit code %r" % (name, x.get("exit_code")))
        check(is_num(x.get("cpu_s")) and x["cpu_s"] > 0, "stage %s: cpu_s %r" % (name, x.get("cpu_s")))
        check((d / name / "stage.json").is_file(), "stage %s: no stage.json" % name)
    for name, x in stages.items():
        if name not in run_stages:
            check(x.get("exit_code") == -1, "stage %s: ran (exit %r), not asked for" % (name, x.get("exit_code")))
    variants = get(s, "variant_rows") or []
    check([r.get("id") for r in variants] == list(VARIANT_STAGE_OF),
          "variant_rows %r, expected %r" % ([r.get("id") for r in variants], list(VARIANT_STAGE_OF)))
    for r in variants:
        rid = r.get("id")
        check(r.get("stage") == VARIANT_STAGE_OF.get(rid), "%s: stage %r" % (rid, r.get("stage")))
        check(r.get("verdict") in VERDICTS, "%s: verdict %r" % (rid, r.get("verdict")))
        if r.get("stage") not in run_stages:
            check(not r.get("items"), "%s: items although its stage was not run" % rid)
    out = {r.get("id"): r for r in variants}
    for r in rows:
        rid = r.get("id")
        out[rid] = r
        check(r.get("verdict") in VERDICTS, "%s: verdict %r" % (rid, r.get("verdict")))
        check(r.get("stage") == STAGE_OF.get(rid), "%s: stage %r" % (rid, r.get("stage")))
        items = r.get("items") or []
        if STAGE_OF.get(rid) not in run_stages:
            check(not items, "%s: items although its stage was not run" % rid)
            check(r.get("verdict") == "INCONCLUSIVE", "%s: %s without its stage" % (rid, r.get("verdict")))
            check(any("was not run" in n for n in r.get("notes") or []), "%s: no 'was not run' note" % rid)
            continue
        if not check(items, "%s: no items although its stage ran" % rid):
            continue
        for i in items:
            for k in ("name", "mean", "se", "n", "band_lo", "band_hi", "verdict"):
                check(k in i, "%s: item without %s: %r" % (rid, k, i))
            if not all(k in i for k in ("mean", "se", "n", "band_lo", "band_hi", "verdict")):
                continue
            check(i["verdict"] in VERDICTS, "%s: item verdict %r" % (rid, i["verdict"]))
            check(i["verdict"] == judge(i), "%s, %s: verdict %s, the pass rule gives %s (mean %r, "
                  "se %r, n %r, band [%r, %r])" % (rid, i["name"], i["verdict"], judge(i), i["mean"],
                                                   i["se"], i["n"], i["band_lo"], i["band_hi"]))
        kinds = {i.get("verdict") for i in items}
        combined = "MISS" if "MISS" in kinds else "INCONCLUSIVE" if "INCONCLUSIVE" in kinds else "PASS"
        check(r.get("verdict") == combined, "%s: row verdict %s, its items give %s" % (rid, r.get("verdict"), combined))
        check(r.get("seeds") == min(i.get("n", 0) for i in items),
              "%s: seeds %r is not the smallest n of its items" % (rid, r.get("seeds")))
        if rid not in not_quasi_static:
            check("accepted below 5 %: no" not in (r.get("quasi_static") or ""),
                  "%s: not quasi-static: %s" % (rid, r.get("quasi_static")))
    check((d / "report.md").is_file(), "no report.md")
    if (d / "report.md").is_file():
        text = (d / "report.md").read_text()
        for rid in ROWS:
            check(("| %s | " % rid) in text, "report.md: no row %s" % rid)
    return out


def item_band(rows, rid, index, lo, hi, why):
    items = (rows.get(rid) or {}).get("items") or []
    if not check(index < len(items), "%s: no item %d" % (rid, index)):
        return
    band({"x": items[index].get("mean")}, "x", lo, hi, "%s, %s: %s" % (rid, items[index].get("name"), why))


def reproduce_reduced(d):
    # --quick --samples 5 --stages voronoi,envelope: V1 on 5 tessellations of 20×20 cells,
    # E1 on five 6×6 perfect packings in the membrane (the thesis's sample).
    rows = reproduce_rows(d, {"voronoi", "envelope"})
    v1, e1 = rows.get("V1", {}), rows.get("E1", {})
    equal(v1, "seeds", 5)
    equal(e1, "seeds", 5)
    items = v1.get("items") or []
    check(len(items) == 10, "V1: %d items, expected 8 classes and 2 identities" % len(items))
    if len(items) == 10:
        total = sum(i["mean"] for i in items[:8])
        check(99 <= total <= 100 + 1e-9, "V1: the classes 3–10 hold %g %% of the cells" % total)
        item_band(rows, "V1", 3, 36.9, 38.9, "MEASURED 37.9; the share of hexagons")
        equal(items[8], "mean", 0)  # Σ edges − 6N
        item_band(rows, "V1", 9, 0, 1e-12, "MEASURED 1.4e-16; areas tile the domain")
        item_band(rows, "V1", 2, 25.4, 26.4, "MEASURED 25.9 % pentagons")
        # MEASURED PASS, but the pentagons' mean 25.900000000000002 sits on the band's end
        # 25.9 (518 of 2000 cells): judged, not inconclusive, is what is robust to assert
        check(v1.get("verdict") in ("PASS", "MISS"), "V1: %s with 5 seeds" % v1.get("verdict"))
    check(len(e1.get("items") or []) == 3, "E1: 3 items expected")
    # E1 on the thesis's sample: five 6×6 jagged packings in the membrane, |dσ| = 10⁻³ p
    item_band(rows, "E1", 0, 97.2, 103.2, "MEASURED φ 100.24 ± 3 (membrane sample)")
    item_band(rows, "E1", 1, 86.4, 92.4, "MEASURED ψ 89.35 ± 3 (membrane sample, lab/README.md)")
    item_band(rows, "E1", 2, 7.9, 13.9, "MEASURED φ − ψ 10.89 ± 3")
    # ψ ≈ 89° lies 11° above the band 66.4–78.4 with se ≈ 1.0: a MISS by any margin
    check(e1.get("verdict") == "MISS", "E1: %s (MEASURED MISS: ψ ≈ 89° > 78.4°)" % e1.get("verdict"))
    check(any("thesis's sample" in n for n in e1.get("notes") or []), "E1: judged on the membrane sample")
    check("accepted below 5 %: yes" in (e1.get("quasi_static") or ""), "E1: quasi-static check")


def reproduce_quick(d):
    # --quick --samples 2: every stage on small samples; two seeds (one for critical and
    # cyclic), so every verdict is INCONCLUSIVE by the pass rule. C1's reduced cyclic run
    # (t0 of --quick) is not quasi-static (MEASURED 20 %). The membrane response on 6×6
    # samples fails at q/p = 0.7 (MEASURED: seed 2 detaches grain 30 on the way at 160 and
    # 1280 kPa, seed 1's plastic envelope at 1280 kPa is zero), so its stage exits 1 and the
    # q/p = 0.7 items of E2–E4 are not checked; its 8-direction probes change by 5.7 % at half
    # the ramp rate (MEASURED), over the 5 % of the quasi-static check.
    rows = reproduce_rows(d, {"voronoi", "envelope", "envelope_periodic", "response",
                              "response_periodic", "biaxial", "critical", "cyclic"},
                          not_quasi_static={"C1", "E2", "E3", "E4", "E5"}, failing={"response"})
    for rid, r in rows.items():
        check(r.get("verdict") == "INCONCLUSIVE", "%s: %s with fewer than 5 seeds" % (rid, r.get("verdict")))
    item_band(rows, "V1", 3, 34.9, 36.9, "MEASURED 35.9 % hexagons on 2 × 20×20 cells")
    item_band(rows, "B1", 0, 0.0125, 0.0153, "MEASURED peak ε1 0.0139 ± 10 %")
    item_band(rows, "B1", 2, 0.09, 0.15, "MEASURED post-peak drop 0.118")
    item_band(rows, "B2", 0, 0.91, 0.97, "MEASURED β 0.940 ± 0.03 (q = c p^β at the peaks)")
    item_band(rows, "B2", 1, 0.66, 0.73, "MEASURED c 0.694 ± 5 %")
    item_band(rows, "B2", 2, 44.7, 48.7, "MEASURED tangent angle at 160 kPa 46.7 ± 2°")
    item_band(rows, "B3", 0, 47.7, 55.7, "MEASURED band angle 51.7 ± 4°")
    items = (rows.get("B3") or {}).get("items") or [{}]
    # Roscoe 45° + ψ/2 from εv by the contour strain (was 40.5 from the membrane's area)
    band(items[0], "band_lo", 35.6, 39.6, "B3: Roscoe − error, MEASURED 37.6")
    band(items[0], "band_hi", 76.6, 80.6, "B3: Coulomb + error, MEASURED 78.6")
    item_band(rows, "B4", 0, 0.30, 0.45, "MEASURED |Δe| / e 0.374 (one seed, --quick strain)")
    item_band(rows, "B5", 0, 0.40, 0.47, "MEASURED ν0 0.435 (2D reading)")
    # the thesis's sample (membrane, |dσ| = 10⁻³ p) and our periodic cell beside it
    item_band(rows, "E1", 0, 98.3, 104.3, "MEASURED φ 101.3 ± 3 (membrane)")
    item_band(rows, "E1", 1, 86.4, 92.4, "MEASURED ψ 89.4 ± 3 (membrane)")
    item_band(rows, "E3", 0, 241.4, 266.8, "MEASURED E(160 kPa) 254.1 MPa ± 5 % (membrane)")
    item_band(rows, "E3", 3, 0.297, 0.327, "MEASURED ν 0.312 (membrane)")
    item_band(rows, "E5", 0, 0, 0.6, "MEASURED 0.33 (membrane): the hypoplastic law fits worse")
    item_band(rows, "E1-periodic", 0, 93.5, 99.5, "MEASURED φ 96.5 ± 3")
    item_band(rows, "E1-periodic", 1, 84.3, 90.3, "MEASURED ψ 87.3 ± 3")
    item_band(rows, "E2-periodic", 2, 0.34, 0.54, "MEASURED |α| at q/p = 0.7: 0.44")
    item_band(rows, "E3-periodic", 0, 204.6, 226.1, "MEASURED E(160 kPa) 215.4 MPa ± 5 %")
    item_band(rows, "E3-periodic", 3, 0.256, 0.286, "MEASURED ν 0.271")
    item_band(rows, "E4-periodic", 4, 0.38, 0.44, "MEASURED ψ crosses 90° at q/p 0.4125")
    item_band(rows, "E5-periodic", 0, 0, 0.2, "MEASURED 0.070: the hypoplastic law fits worse")
    item_band(rows, "C1", 1, 0.825, 0.836, "MEASURED Φ 0.8306")
    item_band(rows, "C1", 2, 0, 0.003, "MEASURED Φ rise 8.2e-4")


KINDS = {"envelope": envelope, "response": response, "stability": stability,
         "superposition": superposition, "yield-probe": yield_probe, "strain-path": strain_path,
         "reproduce-reduced": reproduce_reduced, "reproduce-quick": reproduce_quick}


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in KINDS:
        sys.exit("usage: check_summary.py {%s} DIR" % ",".join(KINDS))
    kind, d = sys.argv[1], Path(sys.argv[2])
    try:
        KINDS[kind](d)
    except (OSError, ValueError) as e:
        fail("cannot read the outputs: %s" % e)
    for f in failures:
        print("check_summary %s: %s" % (kind, f))
    if failures:
        sys.exit(1)
    print("check_summary %s: all checks passed" % kind)


if __name__ == "__main__":
    main()
