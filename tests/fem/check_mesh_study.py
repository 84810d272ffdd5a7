#!/usr/bin/python3
"""Checks `fedem mesh-study` (studies/mesh_study.h).

    check_mesh_study.py quick FEDEM PRM DIR   run --quick into DIR and check its outputs (10
                                              steps, more where a DEM run cut steps)
    check_mesh_study.py full FEDEM PRM DIR REFERENCE
                                              run the full study into DIR and compare it
                                              with the committed REFERENCE/summary.json

Both check, against the run directories themselves: the meshes (h, h/sqrt 2, h/2 from the
file's or the quick 2 x 4 cells), every run ok, one output per step plus the initial one, the
largest shear strain of every output recomputed from points.h5, the per-point localisation
indicators of the last output against the run's summary.json (points with d2W < 0, the
smallest normalised det of the acoustic tensor, within the 1e-10 of its ties), the axial strains at which it
reaches 0.05 and 0.1 recomputed by interpolation, width / h, the CSV against the JSON, no NaN.
`full` also compares the band inclination (2 deg), width (10 %) and the largest shear strain
(2 %) with the reference.
"""
import csv
import json
import math
import os
import subprocess
import sys

import h5py


def fail(message):
    sys.exit("check_mesh_study: " + message)


def no_nan(x, where):
    if isinstance(x, float) and not math.isfinite(x):
        fail("%s: %r (NaN must be null)" % (where, x))
    if isinstance(x, dict):
        for k, v in x.items():
            no_nan(v, where + "." + k)
    if isinstance(x, list):
        for i, v in enumerate(x):
            no_nan(v, "%s[%d]" % (where, i))


def first_reaching(e, v, level):
    for k in range(len(v)):
        if v[k] >= level:
            if k == 0:
                return e[0]
            t = (level - v[k - 1]) / (v[k] - v[k - 1])
            return e[k - 1] + t * (e[k] - e[k - 1])
    return None


def close(a, b, rel, what):
    if a is None or b is None:
        if a is not b:
            fail("%s: %r against %r" % (what, a, b))
        return
    if abs(a - b) > rel * max(abs(a), abs(b), 1e-300):
        fail("%s: %r against %r (relative tolerance %g)" % (what, a, b, rel))


def check(directory, cells, steps, axial, at_least=False):
    """steps: the accepted steps expected of each mesh (cut steps add to the nominal); with
    at_least, a run that cut steps (a DEM run may) has more than the nominal, one that cut none
    exactly the nominal."""
    with open(os.path.join(directory, "summary.json")) as f:
        text = f.read()
    if "NaN" in text:
        fail("summary.json holds NaN")
    s = json.loads(text)
    no_nan(s, "summary")
    meshes = s["meshes"]
    factors = [1., math.sqrt(2.), 2.]
    if len(meshes) != 3:
        fail("%d meshes, expected 3" % len(meshes))
    width = None
    seen = []
    for m, f in zip(meshes, factors):
        name = "mesh_%dx%d" % (m["cells_x"], m["cells_y"])
        expected = (round(cells[0] * f), round(cells[1] * f))
        if (m["cells_x"], m["cells_y"]) != expected:
            fail("%s: expected %d x %d cells" % (name, *expected))
        if not m["ok"]:
            fail("%s: %s" % (name, m["status"]))
        expected_steps = steps[len(seen)]
        seen.append(name)
        run = os.path.join(directory, "runs", name)
        with open(os.path.join(run, "summary.json")) as f:
            run_summary = json.load(f)
        if run_summary["n_steps"] != m["steps"]:
            fail("%s: %d steps, its summary.json %d" % (name, m["steps"], run_summary["n_steps"]))
        cut = at_least and sum(run_summary["step_cuts"]) > 0
        if m["steps"] <= expected_steps if cut else m["steps"] != expected_steps:
            fail("%s: %d steps, expected %s%d" % (name, m["steps"], "more than " * cut,
                                                  expected_steps))
        with h5py.File(os.path.join(run, "points.h5"), "r") as h5:
            xy = h5["coordinates"][()]
            groups = sorted(k for k in h5.keys() if k.startswith("output_"))
            maxima = [float(h5[g]["shear_strain"][()].max()) for g in groups]
            last = h5[groups[-1]]
            negative = int((last["second_order_work"][()] < 0.).sum())
            lowest = float(last["min_det_acoustic_normalized"][()].min())
        # the per-point localisation indicators agree with the run's own summary
        if negative != run_summary["negative_second_order_work_qps"]:
            fail("%s: %d points with d2W < 0 in points.h5, %d in its summary.json" % (
                name, negative, run_summary["negative_second_order_work_qps"]))
        # (summary.json's minimum breaks ties between mirror-image points at 1e-10, so it
        # may be a point whose value is above the exact minimum by less than that)
        if abs(lowest - run_summary["min_normalized_det_acoustic"]) > 1e-10:
            fail("%s: smallest normalised det %r in points.h5, %r in its summary.json" % (
                name, lowest, run_summary["min_normalized_det_acoustic"]))
        width = width or xy[:, 0].max() + xy[:, 0].min()  # Gauss points symmetric about W/2
        close(m["h_m"], width / m["cells_x"], 1e-9, name + " h")
        if len(groups) != m["steps"] + 1:
            fail("%s: %d outputs, expected %d" % (name, len(groups), m["steps"] + 1))
        e = m["output_axial_strain"]
        if abs(e[0]) > 1e-15 or abs(e[-1] - axial) > 1e-12 * axial or e != sorted(e):
            fail("%s: output axial strains %r do not run from 0 to %g" % (name, e, axial))
        for k, (a, b) in enumerate(zip(m["output_max_shear_strain"], maxima)):
            close(a, b, 1e-12, "%s output %d largest shear strain" % (name, k))
        close(m["max_shear_strain"], maxima[-1], 1e-12, name + " max_shear_strain")
        for level, key in ((0.05, "axial_strain_at_max_shear_strain_0.05"),
                           (0.1, "axial_strain_at_max_shear_strain_0.10")):
            close(m[key], first_reaching(e, maxima, level), 1e-9, "%s %s" % (name, key))
        if m["band_detected"]:
            close(m["band_width_over_h"], m["band_width_m"] / m["h_m"], 1e-12, name + " w/h")
            if not 0. <= m["band_inclination_deg"] <= 90.:
                fail("%s: inclination %r outside [0, 90]" % (name, m["band_inclination_deg"]))
            if m["band_arms"] != len(m["band_arm_measurements"]):
                fail("%s: band_arms against the measurements" % name)
        elif m["band_width_m"] is not None or not m["band_reason"]:
            fail("%s: no band, but a width or no reason" % name)
    with open(os.path.join(directory, "mesh_study.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    if len(rows) != 3:
        fail("mesh_study.csv has %d rows" % len(rows))
    for r, m in zip(rows, meshes):
        if int(r["cells_x"]) != m["cells_x"] or int(r["steps"]) != m["steps"]:
            fail("mesh_study.csv row %s differs from the JSON" % r["cells_x"])
        if m["band_detected"]:
            close(float(r["band_width_m"]), m["band_width_m"], 1e-9, "csv width")
    if not os.path.exists(os.path.join(directory, "mesh_study.md")):
        fail("no mesh_study.md")
    return s


def main():
    mode, fedem, prm, directory = sys.argv[1:5]
    args = [fedem, "mesh-study", prm, "--out", directory, "--no-plot"]
    if mode == "quick":
        args.append("--quick")
    r = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(r.stdout[-3000:])
    if r.returncode != 0:
        fail("fedem mesh-study exited with %d" % r.returncode)
    if mode == "quick":
        check(directory, (2, 4), [10, 10, 10], 0.02, at_least=True)
    else:
        with open(os.path.join(sys.argv[5], "summary.json")) as f:
            ref = json.load(f)
        r0 = ref["meshes"][0]
        s = check(directory, (r0["cells_x"], r0["cells_y"]), [q["steps"] for q in ref["meshes"]],
                  r0["output_axial_strain"][-1])
        for m, q in zip(s["meshes"], ref["meshes"]):
            name = "mesh %d x %d" % (m["cells_x"], m["cells_y"])
            if m["band_detected"] != q["band_detected"] or m["band_arms"] != q["band_arms"]:
                fail("%s: band %s/%d arms, reference %s/%d" % (
                    name, m["band_detected"], m["band_arms"], q["band_detected"],
                    q["band_arms"]))
            if m["band_detected"]:
                if abs(m["band_inclination_deg"] - q["band_inclination_deg"]) > 2.:
                    fail("%s: inclination %.2f, reference %.2f" % (
                        name, m["band_inclination_deg"], q["band_inclination_deg"]))
                close(m["band_width_m"], q["band_width_m"], 0.1, name + " band width")
            close(m["max_shear_strain"], q["max_shear_strain"], 0.02, name + " max shear")
    print("check_mesh_study: ok")


if __name__ == "__main__":
    main()
