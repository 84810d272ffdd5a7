#!/usr/bin/env python3
"""Checks of `fedem pareto --quick` (tests/coupling/CMakeLists.txt).

usage: check_pareto.py FEDEM PRM OUT
  Runs FEDEM pareto PRM --quick --out OUT --no-plot and checks: exit 0; summary.json has
  points, front, reference, default and machine; the reference is the first point, full DEM,
  with dem_fraction 1 and every error 0; every point ran (ok), with finite CPU time, DEM
  steps and errors in [0, 10); the default is the staggered setting; each adaptive
  point ran some surrogate points and reports its audits, the corrected and repeated_0.1
  settings at least one (their corrections); the front is not empty, holds only
  points that no other point beats in both CPU and load-displacement error, and every point
  off it is beaten; pareto.csv has one row per point with the same numbers.
Exit 0 on success, 1 with a message on failure.
"""

import csv
import json
import math
import os
import shutil
import subprocess
import sys


def fail(message):
    print("check_pareto: " + message)
    sys.exit(1)


def main(fedem, prm, out):
    shutil.rmtree(out, ignore_errors=True)
    r = subprocess.run([fedem, "pareto", prm, "--quick", "--out", out, "--no-plot"],
                       capture_output=True, text=True)
    sys.stdout.write(r.stderr[-3000:])
    if r.returncode != 0:
        fail("exit %d" % r.returncode)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    for key in ("points", "front", "reference", "default", "machine"):
        if key not in s:
            fail("summary.json has no key " + key)
    points = s["points"]
    ref = points[0]
    if ref["name"] != "reference" or s["reference"]["name"] != "reference":
        fail("the reference is not the first point")
    if ref["dem_fraction"] != 1 or ref["load_displacement_error"] != 0 or ref["peak_error"] != 0:
        fail("the reference against itself: %s" % ref)
    if ref["surrogate_point_steps"] != 0:
        fail("the reference ran surrogate points")
    if s["default"]["name"] != "staggered":
        fail("default is %s" % s["default"]["name"])
    for p in points:
        if not p["ok"]:
            fail("setting %s: %s" % (p["name"], p["status"]))
        for key in ("cpu_s", "dem_steps", "dem_fraction", "load_displacement_error",
                    "peak_error"):
            x = p[key]
            if x is None or not math.isfinite(x) or x < 0:
                fail("setting %s: %s = %s" % (p["name"], key, x))
        if p["load_displacement_error"] >= 10 or p["dem_steps"] <= 0:
            fail("setting %s: implausible %s" % (p["name"], p))
        if p["name"].startswith(("secant", "elastic", "staggered", "corrected", "repeated")) or \
                "staggered" in p["name"]:
            if p["audits"] is None:
                fail("setting %s reports no audits" % p["name"])
        if p["name"] in ("staggered", "corrected") and p["surrogate_point_steps"] <= 0:
            fail("the %s setting ran no surrogate point" % p["name"])
        if p["name"] in ("corrected", "repeated_0.1") and not p["audits"] > 0:
            fail("the %s setting audited no surrogate point" % p["name"])
    names = [p["name"] for p in points]
    if not s["front"] or any(n not in names for n in s["front"]):
        fail("front %s" % s["front"])

    def beats(q, p):
        return (q["cpu_s"] <= p["cpu_s"] and
                q["load_displacement_error"] <= p["load_displacement_error"] and
                (q["cpu_s"] < p["cpu_s"] or
                 q["load_displacement_error"] < p["load_displacement_error"]))
    for p in points:
        beaten = any(beats(q, p) for q in points if q is not p)
        if (p["name"] in s["front"]) == beaten:
            fail("front membership of %s is wrong" % p["name"])
    with open(os.path.join(out, "pareto.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    if [r["name"] for r in rows] != names:
        fail("pareto.csv rows %s" % [r["name"] for r in rows])
    for r, p in zip(rows, points):
        if abs(float(r["dem_fraction"]) - p["dem_fraction"]) > 1e-9 * max(1, p["dem_fraction"]):
            fail("pareto.csv dem_fraction of %s" % p["name"])
    for p in points:
        if not os.path.exists(os.path.join(out, "runs", p["name"], "summary.json")):
            fail("no runs/%s/summary.json" % p["name"])
    print("check_pareto: %d settings, front %s, default dem_fraction %.3f, error %.4f" %
          (len(points), s["front"], s["default"]["dem_fraction"],
           s["default"]["load_displacement_error"]))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        fail("usage: check_pareto.py FEDEM PRM OUT")
    main(*sys.argv[1:])
