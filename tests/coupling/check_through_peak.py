#!/usr/bin/env python3
"""Checks of `fedem through-peak` (tests/coupling/CMakeLists.txt).

usage: check_through_peak.py quick FEDEM PRM OUT
       check_through_peak.py full FEDEM PRM OUT REFERENCE_SUMMARY
       check_through_peak.py check OUT
       check_through_peak.py tampered OUT
  quick: runs FEDEM through-peak PRM --quick --out OUT --no-plot, then `check`.
  full: runs FEDEM through-peak PRM --out OUT --no-plot, then `check`, then compares with
    the committed REFERENCE_SUMMARY loosely: the same methods, each with the same ok, a
    peak step within 1 of the reference's and, for a failed run, a failed step within 1.
  check: the outputs in OUT: summary.json has problem, quick, machine and methods (probe,
    condensed, elastic, in this order) and no NaN or infinity; every method ran
    (runs/METHOD/summary.json with its tangent_method) and has rows in through_peak.csv;
    the rows of a method are its steps 1..steps_accepted and agree with the JSON (Newton
    iterations total, max, before and after the peak, cuts, method_ok); every accepted step
    took at least one Newton iteration; peak_step is the row of largest |force|, with its
    force and axial strain; failed_step is null exactly when ok, else steps_accepted + 1;
    the condensed record is present exactly for the condensed method, its fallbacks are the
    sum of its reasons and at least the sum of its per-step column, and every accepted step
    condensed at least one network; through_peak.md has a row per method; each method's
    onsets (loss_of_ellipticity, negative_second_order_work) and peak_state agree with its
    run's summary.json (step, point, p, q, theta); the standalone RVE sits at the median of
    the methods' first-onset pressures (of the peaks without any onset), its
    stable/unstable q/p are those of its trials, its map states lie at or below the failure
    q/p with d2W_min < 0 exactly when they have unstable directions, standalone_d2w.csv has
    one row per direction of each measured state, and the comparison keys are consistent.
  tampered: `check` on a copy of OUT with the last CSV row of the condensed method dropped
    must fail (the checker can fail); exit 0 when it does.
Exit 0 on success, 1 with a message on failure.
"""

import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

METHODS = ["probe", "condensed", "elastic"]


class CheckFailed(Exception):
    pass


def fail(message):
    raise CheckFailed(message)


def reject_constant(name):
    fail("summary.json holds %s" % name)


def read_rows(out):
    with open(os.path.join(out, "through_peak.csv")) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def check(out):
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f, parse_constant=reject_constant)
    for key in ("problem", "quick", "machine", "methods"):
        if key not in s:
            fail("summary.json has no key " + key)
    names = [m["method"] for m in s["methods"]]
    if names != METHODS:
        fail("methods %s, expected %s" % (names, METHODS))
    rows = read_rows(out)
    with open(os.path.join(out, "through_peak.md")) as f:
        md = f.read()
    for m in s["methods"]:
        name = m["method"]
        run_summary = os.path.join(out, "runs", name, "summary.json")
        if not os.path.exists(run_summary):
            fail("no runs/%s/summary.json" % name)
        with open(run_summary) as f:
            run = json.load(f)
        if run.get("tangent_method") != name:
            fail("runs/%s ran tangent_method %s" % (name, run.get("tangent_method")))
        if "| %s |" % name not in md:
            fail("through_peak.md has no row of %s" % name)
        mine = [r for r in rows if r["method"] == name]
        n = m["steps_accepted"]
        if not mine:
            fail("method %s has no row in through_peak.csv" % name)
        if len(mine) != n or [int(r["step"]) for r in mine] != list(range(1, n + 1)):
            fail("method %s: steps_accepted %d, csv steps %s" %
                 (name, n, [r["step"] for r in mine]))
        its = [int(r["newton_iterations"]) for r in mine]
        cuts = [int(r["cuts"]) for r in mine]
        force = [float(r["platen_force_N_per_m"]) for r in mine]
        strain = [float(r["axial_strain"]) for r in mine]
        for x in force + strain:
            if not math.isfinite(x):
                fail("method %s: a non-finite force or strain in the csv" % name)
        if min(its) < 1:
            fail("method %s: an accepted step with %d Newton iterations" % (name, min(its)))
        if sum(its) != m["newton_iterations"] or max(its) != m["max_newton_iterations"]:
            fail("method %s: csv iterations %d (max %d), json %d (max %d)" %
                 (name, sum(its), max(its), m["newton_iterations"], m["max_newton_iterations"]))
        if sum(cuts) != m["cuts"]:
            fail("method %s: csv cuts %d, json %d" % (name, sum(cuts), m["cuts"]))
        if any(int(r["method_ok"]) != int(m["ok"]) for r in mine):
            fail("method %s: method_ok disagrees with ok = %s" % (name, m["ok"]))
        k = m["peak_step"]
        largest = max(abs(f) for f in force)
        if k is None or not 1 <= k <= n or abs(force[k - 1]) != largest:
            fail("method %s: peak_step %s, largest |force| %g at row %d" %
                 (name, k, largest, 1 + [abs(f) for f in force].index(largest)))
        if abs(m["peak_reaction_force_N_per_m"] - force[k - 1]) > 1e-9 * largest or \
                abs(m["peak_axial_strain"] - strain[k - 1]) > 1e-9 * abs(strain[k - 1]):
            fail("method %s: peak force or strain disagrees with row %d" % (name, k))
        if m["newton_iterations_before_peak"] != sum(its[:k]) or \
                m["newton_iterations_after_peak"] != sum(its[k:]):
            fail("method %s: iterations before/after the peak %d/%d, csv %d/%d" %
                 (name, m["newton_iterations_before_peak"], m["newton_iterations_after_peak"],
                  sum(its[:k]), sum(its[k:])))
        if m["ok"] != (m["failed_step"] is None) or \
                (not m["ok"] and m["failed_step"] != n + 1):
            fail("method %s: ok %s, failed_step %s, %d steps" % (name, m["ok"], m["failed_step"], n))
        for key in ("cpu_s", "wall_s", "dem_steps"):
            if m[key] is None or not m[key] > 0:
                fail("method %s: %s = %s" % (name, key, m[key]))
        c = m["condensed"]
        if (c is not None) != (name == "condensed"):
            fail("method %s: condensed record %s" % (name, c))
        if c is None:
            if any(r["condensed_fallbacks"] != "" for r in mine):
                fail("method %s has condensed columns" % name)
            continue
        if c["fallbacks"] != sum(c["fallbacks_by_reason"].values()):
            fail("condensed: fallbacks %s, by reason %s" % (c["fallbacks"], c["fallbacks_by_reason"]))
        per_step = [float(r["condensed_fallbacks"]) for r in mine]
        tangents = [float(r["condensed_tangents"]) for r in mine]
        if sum(per_step) > c["fallbacks"] or sum(tangents) > c["tangents"] or min(tangents) < 1:
            fail("condensed: per-step fallbacks %s / tangents %s against %s / %s" %
                 (sum(per_step), tangents, c["fallbacks"], c["tangents"]))
        if run.get("condensed_fallbacks") != c["fallbacks"]:
            fail("condensed: runs/condensed/summary.json condensed_fallbacks %s, study %s" %
                 (run.get("condensed_fallbacks"), c["fallbacks"]))
    check_onsets(out, s)
    return s


def close(a, b, rel=1e-9):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1.0)


def check_state(name, key, state, step, point):
    """A method's state record against its run's own summary.json (step, point, p, q)."""
    if (state is None) != (step is None):
        fail("method %s: %s %s, the run's onset step %s" % (name, key, state, step))
    if state is None:
        return
    if state["step"] != step:
        fail("method %s: %s at step %s, the run's at %s" % (name, key, state["step"], step))
    if state["point"] != point["index"] or not close(state["p_Pa"], point["p_Pa"]) or \
            not close(state["q_Pa"], point["q_Pa"]):
        fail("method %s: %s %s, the run's point %s" % (name, key, state, point))
    if not close(state["q_over_p"], state["q_Pa"] / state["p_Pa"]):
        fail("method %s: %s q_over_p %s != q/p" % (name, key, state["q_over_p"]))


def check_onsets(out, s):
    """The onsets of each method against its run's summary.json, the standalone RVE against its
    own trials, the comparison keys against both, and standalone_d2w.csv against the map."""
    onset_p, peak_p = [], []
    st = s.get("standalone")
    if st is None:
        fail("summary.json has no key standalone")
    for m in s["methods"]:
        name = m["method"]
        for key in ("loss_of_ellipticity", "negative_second_order_work", "peak_state",
                    "onset_q_over_p_over_standalone_failure", "standalone_map_q_over_p",
                    "onset_direction_in_standalone_cone"):
            if key not in m:
                fail("method %s has no key %s" % (name, key))
        with open(os.path.join(out, "runs", name, "summary.json")) as f:
            run = json.load(f)
        check_state(name, "loss_of_ellipticity", m["loss_of_ellipticity"],
                    run["localization_onset_step"], run["localization_onset_point"])
        neg = m["negative_second_order_work"]
        check_state(name, "negative_second_order_work", neg,
                    run["negative_second_order_work_onset_step"],
                    run["negative_second_order_work_onset_point"])
        if neg is not None and not close(neg["stress_increment_theta_deg"],
                                         run["negative_second_order_work_onset_point"][
                                             "stress_increment_theta_deg"]):
            fail("method %s: theta %s, the run's %s" % (name, neg["stress_increment_theta_deg"],
                 run["negative_second_order_work_onset_point"]["stress_increment_theta_deg"]))
        peak = m["peak_state"]
        if peak is None or peak["step"] != m["peak_step"]:
            fail("method %s: peak_state %s, peak_step %s" % (name, peak, m["peak_step"]))
        peak_p.append(peak["p_Pa"])
        first = [x for x in (m["loss_of_ellipticity"], neg) if x is not None]
        first = min(first, key=lambda x: x["step"]) if first else None
        if first is not None:
            onset_p.append(first["p_Pa"])
        ratio = m["onset_q_over_p_over_standalone_failure"]
        if (ratio is None) != (first is None or not st["ran"]):
            fail("method %s: onset over failure %s with onset %s, standalone ran %s" %
                 (name, ratio, first, st["ran"]))
        if ratio is not None and not close(ratio, first["q_over_p"] / st["stable_q_over_p"]):
            fail("method %s: onset over failure %s != %s / %s" %
                 (name, ratio, first["q_over_p"], st["stable_q_over_p"]))
        below = m["standalone_map_q_over_p"]
        if below is not None and below > first["q_over_p"] + 1e-9:
            fail("method %s: map state %s above the onset's q/p %s" %
                 (name, below, first["q_over_p"]))
    pressures = sorted(onset_p or peak_p)
    n = len(pressures)
    median = pressures[n // 2] if n % 2 else 0.5 * (pressures[n // 2 - 1] + pressures[n // 2])
    if not close(st["pressure_Pa"], median):
        fail("standalone at p = %s Pa, the median onset (or peak) pressure %s" %
             (st["pressure_Pa"], median))
    if not st["ran"]:
        return
    trials = st["trials"]
    stable = [t["q_over_p"] for t in trials if t["stable"]]
    unstable = [t["q_over_p"] for t in trials if not t["stable"]]
    if not trials or st["stable_q_over_p"] != (max(stable) if stable else 0.0):
        fail("standalone: stable_q_over_p %s, the trials at rest %s" %
             (st["stable_q_over_p"], stable))
    if unstable and (st["unstable_q_over_p"] != min(unstable) or
                     min(unstable) <= st["stable_q_over_p"]):
        fail("standalone: unstable_q_over_p %s, the trials not at rest %s" %
             (st["unstable_q_over_p"], unstable))
    rows = 0
    for state in st["map"]:
        if state["q_over_p"] > st["stable_q_over_p"] + 1e-9:
            fail("standalone: map state %s above the failure q/p" % state["q_over_p"])
        if state["status"] == "ok":
            rows += st["directions"]
            if state["d2W_min"] is None or \
                    (state["d2W_min"] < 0) != bool(state["unstable_directions_deg"]):
                fail("standalone: map state %s: d2W_min %s, unstable %s" %
                     (state["q_over_p"], state["d2W_min"], state["unstable_directions_deg"]))
    with open(os.path.join(out, "standalone_d2w.csv")) as f:
        csv_rows = [line for line in f if line.strip() and not line.startswith("#")][1:]
    if len(csv_rows) != rows:
        fail("standalone_d2w.csv has %d rows, the map %d" % (len(csv_rows), rows))


def run_fedem(fedem, prm, out, quick):
    shutil.rmtree(out, ignore_errors=True)
    args = [fedem, "through-peak", prm, "--out", out, "--no-plot"] + (["--quick"] if quick else [])
    r = subprocess.run(args, capture_output=True, text=True)
    sys.stdout.write(r.stderr[-3000:])
    if not os.path.exists(os.path.join(out, "summary.json")):
        fail("exit %d and no summary.json" % r.returncode)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    expected = 0 if all(m["ok"] for m in s["methods"]) else 1
    if r.returncode != expected:
        fail("exit %d, expected %d from the statuses" % (r.returncode, expected))


def summary_line(s):
    return ", ".join("%s %s: %d steps, peak %s, %d iterations, %d cuts%s" %
                     (m["method"], "ok" if m["ok"] else "failed", m["steps_accepted"],
                      m["peak_step"], m["newton_iterations"], m["cuts"],
                      ", %s fallbacks" % m["condensed"]["fallbacks"] if m["condensed"] else "")
                     for m in s["methods"])


def main(argv):
    mode = argv[0] if argv else ""
    if mode == "quick" and len(argv) == 4:
        run_fedem(argv[1], argv[2], argv[3], True)
        print("check_through_peak: " + summary_line(check(argv[3])))
    elif mode == "full" and len(argv) == 5:
        run_fedem(argv[1], argv[2], argv[3], False)
        s = check(argv[3])
        with open(argv[4]) as f:
            ref = json.load(f)
        for m, r in zip(s["methods"], ref["methods"]):
            if m["method"] != r["method"] or m["ok"] != r["ok"]:
                fail("%s ok %s, reference %s %s" % (m["method"], m["ok"], r["method"], r["ok"]))
            if abs(m["peak_step"] - r["peak_step"]) > 1:
                fail("%s: peak step %d, reference %d" % (m["method"], m["peak_step"], r["peak_step"]))
            if not m["ok"] and abs(m["failed_step"] - r["failed_step"]) > 1:
                fail("%s: failed at step %d, reference %d" %
                     (m["method"], m["failed_step"], r["failed_step"]))
        print("check_through_peak: " + summary_line(s))
    elif mode == "check" and len(argv) == 2:
        print("check_through_peak: " + summary_line(check(argv[1])))
    elif mode == "tampered" and len(argv) == 2:
        with tempfile.TemporaryDirectory() as tmp:
            copy = os.path.join(tmp, "out")
            shutil.copytree(argv[1], copy, ignore=shutil.ignore_patterns("*.h5", "*.vtu"))
            with open(os.path.join(copy, "through_peak.csv")) as f:
                lines = f.readlines()
            last = max(i for i, line in enumerate(lines) if line.startswith("condensed,"))
            del lines[last]
            with open(os.path.join(copy, "through_peak.csv"), "w") as f:
                f.writelines(lines)
            try:
                check(copy)
            except CheckFailed as e:
                print("check_through_peak: the dropped row is caught: " + str(e))
                return
            fail("a through_peak.csv without its last condensed row passed the checks")
    else:
        fail("usage: check_through_peak.py quick FEDEM PRM OUT | full FEDEM PRM OUT "
             "REFERENCE_SUMMARY | check OUT | tampered OUT")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except CheckFailed as e:
        print("check_through_peak: " + str(e))
        sys.exit(1)
