#!/usr/bin/python3
"""The error of one run's load-displacement curve against a reference run's, by the
definitions of `fedem pareto` (studies/pareto.h, ParetoPoint): the platen force increment
dF = F - F0 at the reference's displacements (linear interpolation), as
sqrt(sum (dF - dF_ref)^2) / sqrt(sum dF_ref^2) over the whole curve, up to the reference's
peak (its largest |F|) and after it, and the peak's |F_peak - F_peak,ref| / |F_peak,ref|.

    compare_curves.py RUN.csv REFERENCE.csv F0 [--json]

RUN.csv and REFERENCE.csv are `fedem run`'s load_displacement.csv; F0 [N/m] is the platen
force of the initial state (sigma0_yy x width: a DEM RVE run's summary.json holds
rve_initial_stress_yy_Pa). A reference displacement outside the run's curve is an error.
"""
import csv
import json
import math
import sys


def curve(path, f0):
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    u = [0.] + [float(r["boundary_displacement_m"]) for r in rows]
    force = [f0] + [float(r["reaction_force_N_per_m"]) for r in rows]
    return u, force


def force_at(u, f, x):
    for i in range(len(u) - 1):
        a, b = u[i], u[i + 1]
        if (x - a) * (x - b) <= 0. and a != b:
            return f[i] + (f[i + 1] - f[i]) * (x - a) / (b - a)
    sys.exit("compare_curves: the run's curve does not reach u = %g m" % x)


def compare(run, reference, f0):
    u, f = curve(run, f0)
    ur, fr = curve(reference, f0)
    peak = max(range(1, len(fr)), key=lambda i: abs(fr[i]))
    sums = {"all": [0., 0.], "pre": [0., 0.], "post": [0., 0.]}
    for i in range(1, len(ur)):
        d = (force_at(u, f, ur[i]) - f0) - (fr[i] - f0)
        r = fr[i] - f0
        for part in ("all", "pre" if i <= peak else "post"):
            sums[part][0] += d * d
            sums[part][1] += r * r
    error = {k: math.sqrt(e / r) if r > 0 else None for k, (e, r) in sums.items()}
    run_peak = max(f[1:], key=abs)
    return {"load_displacement_error": error["all"],
            "load_displacement_error_pre_peak": error["pre"],
            "load_displacement_error_post_peak": error["post"],
            "peak_error": abs(abs(run_peak) - abs(fr[peak])) / abs(fr[peak]),
            "peak_force_N_per_m": abs(run_peak), "reference_peak_force_N_per_m": abs(fr[peak])}


def main(argv):
    if len(argv) not in (3, 4) or (len(argv) == 4 and argv[3] != "--json"):
        sys.exit(__doc__)
    result = compare(argv[0], argv[1], float(argv[2]))
    if len(argv) == 4:
        print(json.dumps(result, indent=1))
        return
    for k, v in result.items():
        print("%-36s %s" % (k, "-" if v is None else "%.6g" % v))


if __name__ == "__main__":
    main(sys.argv[1:])
