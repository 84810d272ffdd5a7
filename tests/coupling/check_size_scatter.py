#!/usr/bin/env python3
"""Checks of `fedem size-scatter` (tests/coupling/CMakeLists.txt).

usage: check_size_scatter.py quick FEDEM PRM OTHER_PRM OUT
       check_size_scatter.py check OUT
       check_size_scatter.py tampered OUT
  quick: runs FEDEM size-scatter PRM --quick --out OUT --no-plot, then `check`; then
    FEDEM size-scatter OTHER_PRM (a problem without DEM RVEs) must exit 2 naming
    Material/Type.
  check: summary.json has kind, conditions, settings, rows, scaling_exponent, machine and
    provenance; each row's samples have levels + 1 rows in size_scatter_samples.csv unless
    listed among its failures; the scatter of every size and level, recomputed here from the
    samples' stresses (the definition of coupling/size_scatter.h, written again), equals the
    JSON's within 1e-9; size_scatter.csv agrees with the JSON.
  tampered: `check` on a copy of OUT with one stress of the samples changed by 1 % must fail
    (the checker can fail); exit 0 when it does.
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


class CheckFailed(Exception):
    pass


def fail(message):
    raise CheckFailed(message)


def norm(s):
    """Frobenius norm of the symmetric tensor of Voigt (xx, yy, xy)."""
    return math.sqrt(s[0] ** 2 + s[1] ** 2 + 2 * s[2] ** 2)


def scatter(paths, levels):
    """(path scatter, [level scatter]) of complete paths, each a list of Voigt stresses."""
    n = len(paths)
    if n < 2:
        return None, [None] * len(levels)
    deviation = response = 0.0
    per_level = []
    for level in levels:
        inc = [[p[level][c] - p[0][c] for c in range(3)] for p in paths]
        mean = [sum(i[c] for i in inc) / n for c in range(3)]
        d = sum(norm([i[c] - mean[c] for c in range(3)]) ** 2 for i in inc) / (n - 1)
        m = norm(mean)
        deviation += d
        response += m * m
        per_level.append(math.sqrt(d) / m if m > 0 else None)
    return (math.sqrt(deviation / response) if response > 0 else None), per_level


def close(a, b, what):
    if a is None or b is None:
        if a is not b:
            fail(f"{what}: {a} against {b}")
        return
    if abs(a - b) > 1e-9 * max(abs(a), abs(b), 1e-300):
        fail(f"{what}: recomputed {a} against {b}")


def check(out):
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    for key in ["kind", "conditions", "settings", "rows", "scaling_exponent", "machine",
                "provenance", "threads", "wall_time_s"]:
        if key not in s:
            fail(f"summary.json lacks '{key}'")
    if s["kind"] != "size_scatter":
        fail(f"kind is {s['kind']}")
    levels = s["settings"]["levels"]
    if [r["cells"] for r in s["rows"]] != s["settings"]["cells"]:
        fail("rows do not follow settings.cells")
    samples = {}
    with open(os.path.join(out, "size_scatter_samples.csv"), newline="") as f:
        for row in csv.DictReader(f):
            key = (int(row["cells"]), int(row["template"]))
            samples.setdefault(key, []).append(
                (int(row["level"]), [float(row["stress_xx_Pa"]), float(row["stress_yy_Pa"]),
                                     float(row["stress_xy_Pa"])]))
    with open(os.path.join(out, "size_scatter.csv"), newline="") as f:
        table = {int(r["cells"]): r for r in csv.DictReader(f)}
    for r in s["rows"]:
        cells = r["cells"]
        if r["grains"] != cells * cells:
            fail(f"{cells}: grains {r['grains']}")
        failed = {int(x.split()[1]) for x in r["failures"]}
        if len(failed) != r["failed"]:
            fail(f"{cells}: {r['failed']} failed against {len(r['failures'])} failures")
        complete = []
        for k in range(r["samples"]):
            pts = samples.get((cells, k))
            if pts is None:
                fail(f"{cells}: template {k} has no rows")
            if [p[0] for p in pts] != list(range(len(pts))):
                fail(f"{cells}: template {k}: levels {[p[0] for p in pts]}")
            if k in failed:
                if len(pts) > levels:
                    fail(f"{cells}: template {k} failed but has every level")
                continue
            if len(pts) != levels + 1:
                fail(f"{cells}: template {k}: {len(pts)} rows, expected {levels + 1}")
            complete.append([p[1] for p in pts])
        total, per_level = scatter(complete, range(1, levels + 1))
        close(total, r["scatter"], f"{cells} x {cells}: scatter")
        if len(per_level) != len(r["level_scatter"]):
            fail(f"{cells}: {len(r['level_scatter'])} level scatters, expected {levels}")
        for level, (a, b) in enumerate(zip(per_level, r["level_scatter"]), start=1):
            close(a, b, f"{cells} x {cells}: level {level}")
        if r["scatter"] is not None and len(complete) >= 2:
            close(r["scatter"] / math.sqrt(2 * (len(complete) - 1)),
                  r["scatter_standard_error"], f"{cells}: standard error")
        c = table.get(cells)
        if c is None:
            fail(f"size_scatter.csv has no row for {cells}")
        if int(c["failed"]) != r["failed"] or int(c["samples"]) != r["samples"]:
            fail(f"size_scatter.csv row {cells} differs from summary.json")
        if r["scatter"] is not None:
            close(float(c["scatter"]), r["scatter"], f"size_scatter.csv {cells}")


def run(command):
    return subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def main(argv):
    mode = argv[1] if len(argv) > 1 else ""
    try:
        if mode == "quick" and len(argv) == 6:
            fedem, prm, other, out = argv[2:6]
            shutil.rmtree(out, ignore_errors=True)
            r = run([fedem, "size-scatter", prm, "--quick", "--out", out, "--no-plot"])
            if r.returncode != 0:
                fail(f"fedem size-scatter exited {r.returncode}:\n{r.stderr}")
            check(out)
            r = run([fedem, "size-scatter", other, "--quick", "--out", out + "_other",
                     "--no-plot"])
            if r.returncode != 2 or "Material/Type" not in r.stderr:
                fail(f"a problem without DEM RVEs: exit {r.returncode}, {r.stderr.strip()}")
        elif mode == "check" and len(argv) == 3:
            check(argv[2])
        elif mode == "tampered" and len(argv) == 3:
            with tempfile.TemporaryDirectory() as tmp:
                copy = os.path.join(tmp, "out")
                shutil.copytree(argv[2], copy)
                path = os.path.join(copy, "size_scatter_samples.csv")
                with open(path, newline="") as f:
                    rows = list(csv.DictReader(f))
                    fields = list(rows[0].keys())
                last = [r for r in rows if r["template"] == "0"][-1]
                last["stress_yy_Pa"] = repr(float(last["stress_yy_Pa"]) * 1.01)
                with open(path, "w", newline="") as f:
                    w = csv.DictWriter(f, fieldnames=fields)
                    w.writeheader()
                    w.writerows(rows)
                try:
                    check(copy)
                except CheckFailed as e:
                    print(f"check_size_scatter: the tampered copy fails as it must: {e}")
                    return 0
                fail("the tampered copy passed the check")
        else:
            print(__doc__, file=sys.stderr)
            return 1
    except CheckFailed as e:
        print(f"check_size_scatter: FAIL: {e}", file=sys.stderr)
        return 1
    print("check_size_scatter: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
