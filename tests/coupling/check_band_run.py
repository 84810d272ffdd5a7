#!/usr/bin/env python3
"""Checks of `fedem run` on the shear-band example's inputs (tests/coupling/CMakeLists.txt).

usage: check_band_run.py cache FEDEM PRM OUT
  The template cache: PRM (its 'Template cache' entry replaced by OUT/templates.h5) run cold
  (no cache file: the log says the templates were prepared and written), then warm (the log
  says they were read), then with another Seed against the same file (the log says the file
  was not used and names the 'seed' line); the cold and warm summary.json are identical but
  for their timing keys, and so are their load_displacement.csv files.
usage: check_band_run.py band FEDEM PRM OUT
  A reduced biaxial_band run: status ok, the peak and band keys present and never NaN, the peak
  keys equal to the row of largest |reaction| of load_displacement.csv, peak_axial_strain
  = -u / H of that row, band_detected a boolean, band_kind none / single / conjugate arms
  with band_arms and band_arm_measurements agreeing with it, band_inclination_deg and
  band_width_m null exactly when nothing was detected (the inclination in [0, 90] and the
  mean of the arms' folded angles), band_angle_deg and band_center_* null exactly when the
  band is not single.
usage: check_band_run.py reduced MAIN_PRM REDUCED_PRM
  The reduced main job follows the main job: REDUCED_PRM sets exactly the entries of
  MAIN_PRM (subsection and name), with the same values except those of REDUCED (the mesh,
  the pool, the strain, the steps, the cache, the snapshots and the output directory).
Exit 0 on success, 1 with a message on failure.
"""

import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

TIMING = {"wall_time_s", "step_wall_time_s", "material_time_s", "material_evaluations_per_s",
          "rve_updates_per_s", "slowest_rve_update_s", "peak_rss_MiB", "provenance"}


def fail(message):
    print("check_band_run.py: FAILED: " + message, file=sys.stderr)
    sys.exit(1)


def write_prm(source, target, cache, replacements=()):
    text = open(source).read()
    text, n = re.subn(r"(set\s+Template cache\s*=).*", r"\g<1> " + cache, text)
    if n != 1:
        fail("%s has no 'Template cache' entry" % source)
    for key, value in replacements:
        text, n = re.subn(r"(set\s+%s\s*=).*" % re.escape(key), r"\g<1> " + value, text)
        if n != 1:
            fail("%s has no '%s' entry" % (source, key))
    open(target, "w").write(text)


def run(fedem, prm, out):
    shutil.rmtree(out, ignore_errors=True)
    r = subprocess.run([fedem, "run", prm, "--output-directory", out],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        fail("fedem run %s exited %d:\n%s" % (prm, r.returncode, r.stdout[-4000:]))
    return r.stdout


def load(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def check_cache(fedem, prm, out):
    os.makedirs(out, exist_ok=True)
    cache = os.path.join(os.path.abspath(out), "templates.h5")
    if os.path.exists(cache):
        os.remove(cache)
    local = os.path.join(out, "cache.prm")
    write_prm(prm, local, cache)
    cold = run(fedem, local, os.path.join(out, "cold"))
    if "prepared 3 templates" not in cold or "wrote '%s'" % cache not in cold:
        fail("the cold run did not prepare and write 3 templates:\n" + cold[:3000])
    if not os.path.exists(cache):
        fail("no cache file " + cache)
    warm = run(fedem, local, os.path.join(out, "warm"))
    if "read 3 templates from '%s'" % cache not in warm:
        fail("the warm run did not read the cache:\n" + warm[:3000])
    a, b = load(os.path.join(out, "cold")), load(os.path.join(out, "warm"))
    keys = set(a) | set(b)
    for k in sorted(keys - TIMING):
        if a.get(k) != b.get(k):
            fail("summary.json key %s: cold %r, warm %r" % (k, a.get(k), b.get(k)))
    la = open(os.path.join(out, "cold", "load_displacement.csv")).read()
    lb = open(os.path.join(out, "warm", "load_displacement.csv")).read()
    if la != lb:
        fail("load_displacement.csv differs between the cold and the warm run")
    # another seed: the file is not used, the log names the differing line, and it is rewritten
    other = os.path.join(out, "other.prm")
    write_prm(prm, other, cache, [("Seed", "4")])
    log = run(fedem, other, os.path.join(out, "other"))
    if "not used (it was written for other parameters, first difference 'seed 4' (file: " \
            "'seed 3'))" not in log or "prepared 3 templates" not in log:
        fail("a cache of other parameters was not refused with its reason:\n" + log[:3000])
    c = load(os.path.join(out, "other"))
    if c["reaction_force_N_per_m"] == a["reaction_force_N_per_m"]:
        fail("seed 4 gave the reaction of seed 3: the samples did not change")
    print("check_band_run.py cache: cold and warm identical (%d keys), reaction %r N/m; "
          "the cache of seed 3 refused for seed 4" % (len(keys - TIMING), a["reaction_force_N_per_m"]))


def check_band(fedem, prm, out):
    os.makedirs(out, exist_ok=True)
    local = os.path.join(out, "band.prm")
    write_prm(prm, local, os.path.join(os.path.abspath(out), "templates.h5"))
    run(fedem, local, os.path.join(out, "run"))
    s = load(os.path.join(out, "run"))
    if s["status"] != "ok":
        fail("status " + s["status"])
    keys = ["peak_reaction_force_N_per_m", "peak_step", "peak_axial_strain", "post_peak_drop",
            "band_detected", "band_kind", "band_arms", "band_inclination_deg", "band_width_m",
            "band_angle_deg", "band_center_x_m", "band_center_y_m", "band_arm_measurements",
            "band_field", "band_output", "band_reason"]
    for k in keys:
        if k not in s:
            fail("summary.json has no key " + k)
        if isinstance(s[k], float) and not math.isfinite(s[k]):
            fail("%s = %r" % (k, s[k]))
    rows = list(csv.DictReader(line for line in open(os.path.join(out, "run", "load_displacement.csv"))
                               if not line.startswith("#")))
    if len(rows) != s["n_steps"]:
        fail("%d rows in load_displacement.csv, n_steps %d" % (len(rows), s["n_steps"]))
    forces = [float(r["reaction_force_N_per_m"]) for r in rows]
    k = max(range(len(forces)), key=lambda i: abs(forces[i]))
    if s["peak_step"] != k + 1:
        fail("peak_step %r, largest |reaction| in row %d" % (s["peak_step"], k + 1))
    if abs(s["peak_reaction_force_N_per_m"] - forces[k]) > 1e-9 * abs(forces[k]):
        fail("peak_reaction_force_N_per_m %r, csv %r" % (s["peak_reaction_force_N_per_m"], forces[k]))
    height = float(re.search(r"set\s+Height\s*=\s*([0-9.eE+-]+)", open(prm).read()).group(1))
    strain = -float(rows[k]["boundary_displacement_m"]) / height
    if abs(s["peak_axial_strain"] - strain) > 1e-9 * abs(strain):
        fail("peak_axial_strain %r, csv %r" % (s["peak_axial_strain"], strain))
    if not isinstance(s["band_detected"], bool):
        fail("band_detected %r is not a boolean" % s["band_detected"])
    kind, arms = s["band_kind"], s["band_arm_measurements"]
    expected = "none" if not s["band_detected"] else "single" if len(arms) == 1 and kind == "single" \
        else "conjugate arms"
    if kind != expected or s["band_arms"] != len(arms) or (kind == "none") != (len(arms) == 0):
        fail("band_kind %r, band_arms %r, %d measurements, band_detected %r"
             % (kind, s["band_arms"], len(arms), s["band_detected"]))
    for k2 in ("band_inclination_deg", "band_width_m"):
        if (s[k2] is None) == s["band_detected"]:
            fail("%s = %r with band_detected %r" % (k2, s[k2], s["band_detected"]))
    for k2 in ("band_angle_deg", "band_center_x_m", "band_center_y_m"):
        if (s[k2] is None) == (kind == "single"):
            fail("%s = %r with band_kind %r" % (k2, s[k2], kind))
    if kind == "single" and not 0 <= s["band_angle_deg"] < 180:
        fail("band_angle_deg %r outside [0, 180)" % s["band_angle_deg"])
    if arms:
        folded = [min(a["angle_deg"] % 180, 180 - a["angle_deg"] % 180) for a in arms]
        mean = sum(folded) / len(folded)
        if not 0 <= s["band_inclination_deg"] <= 90 or abs(s["band_inclination_deg"] - mean) > 1e-9:
            fail("band_inclination_deg %r, the arms' folded mean %r" % (s["band_inclination_deg"], mean))
        width = sum(a["width_m"] for a in arms) / len(arms)
        if abs(s["band_width_m"] - width) > 1e-12:
            fail("band_width_m %r, the arms' mean %r" % (s["band_width_m"], width))
    if s["band_field"] != "shear_strain" or not s["band_output"].startswith("output_"):
        fail("band_field %r, band_output %r" % (s["band_field"], s["band_output"]))
    print("check_band_run.py band: peak %r N/m at step %d (axial strain %.4f), band %s, %d "
          "arm(s) (%s)" % (forces[k], k + 1, strain, kind, len(arms), s["band_reason"] or "ok"))


REDUCED = {("Geometry", "Cells x"), ("Geometry", "Cells y"), ("DEM RVE", "Template pool size"),
           ("DEM RVE", "Template cache"), ("Loading", "Axial strain"), ("Loading", "Axial steps"),
           ("Checkpoint and output", "Snapshot points"), ("Problem", "Output directory")}


def entries(path):
    """{(subsection path, entry): value} of the set lines of a .prm file, comments dropped."""
    section, out = [], {}
    for line in open(path):
        line = line.split("#", 1)[0].strip()
        if line.startswith("subsection "):
            section.append(line[len("subsection "):].strip())
        elif line == "end":
            section.pop()
        elif line.startswith("set "):
            name, _, value = line[4:].partition("=")
            out[("/".join(section), name.strip())] = value.strip()
    return out


def check_reduced(main_prm, reduced_prm):
    a, b = entries(main_prm), entries(reduced_prm)
    if set(a) != set(b):
        fail("entries only in %s: %s; only in %s: %s" % (main_prm, sorted(set(a) - set(b)),
                                                         reduced_prm, sorted(set(b) - set(a))))
    differ = {k for k in a if a[k] != b[k]}
    if not differ <= REDUCED:
        fail("the reduced main job differs from the main job in %s" %
             ", ".join("%s/%s: %r against %r" % (k[0], k[1], b[k], a[k]) for k in sorted(differ - REDUCED)))
    print("check_band_run.py reduced: %d entries, %d reduced (%s)" %
          (len(a), len(differ), ", ".join(sorted(k[1] for k in differ))))


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "reduced":
        check_reduced(sys.argv[2], sys.argv[3])
        return 0
    if len(sys.argv) != 5 or sys.argv[1] not in ("cache", "band"):
        print(__doc__, file=sys.stderr)
        return 2
    _, what, fedem, prm, out = sys.argv
    (check_cache if what == "cache" else check_band)(fedem, prm, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
