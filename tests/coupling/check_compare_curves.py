#!/usr/bin/python3
"""scripts/compare_curves.py on analytic cases: a curve against itself (every error 0), its
force increments scaled by 1.01 (1 % everywhere, the peak 1 % of dF_peak / F_peak), and a
reference displacement beyond the run's curve (an error naming it).

usage: check_compare_curves.py SCRIPT DIR
"""
import json
import os
import subprocess
import sys


def write(path, u, f):
    with open(path, "w") as out:
        out.write("# test curve\nstep,stage,stage_name,lambda,boundary_displacement_m,"
                  "reaction_force_N_per_m,newton_iterations,cuts\n")
        for k, (a, b) in enumerate(zip(u, f), 1):
            out.write("%d,0,axial,%r,%r,%r,1,0\n" % (k, k / len(u), a, b))


def run(script, *args):
    return subprocess.run([sys.executable, script, *args, "--json"], capture_output=True,
                          text=True)


def fail(message):
    sys.exit("check_compare_curves: " + message)


def main(script, directory):
    os.makedirs(directory, exist_ok=True)
    f0 = -8000.
    u = [-2e-4 * k for k in range(1, 11)]
    f = [f0 - 3e4 * (1 - (k / 6. - 1) ** 2) for k in range(1, 11)]  # a peak at k = 6
    ref, scaled, short = (os.path.join(directory, n) for n in ("ref.csv", "scaled.csv",
                                                                "short.csv"))
    write(ref, u, f)
    write(scaled, u, [f0 + 1.01 * (x - f0) for x in f])
    write(short, u[:5], f[:5])
    r = run(script, ref, ref, str(f0))
    same = json.loads(r.stdout)
    for key in ("load_displacement_error", "load_displacement_error_pre_peak",
                "load_displacement_error_post_peak", "peak_error"):
        if same[key] != 0.:
            fail("the curve against itself: %s = %r" % (key, same[key]))
    s = json.loads(run(script, scaled, ref, str(f0)).stdout)
    for key in ("load_displacement_error", "load_displacement_error_pre_peak",
                "load_displacement_error_post_peak"):
        if abs(s[key] - 0.01) > 1e-12:
            fail("dF scaled by 1.01: %s = %r, expected 0.01" % (key, s[key]))
    peak = max(f, key=abs)
    expected = 0.01 * abs(peak - f0) / abs(peak)
    if abs(s["peak_error"] - expected) > 1e-12:
        fail("peak_error %r, expected %r" % (s["peak_error"], expected))
    r = run(script, short, ref, str(f0))
    if r.returncode == 0 or "does not reach u" not in r.stderr:
        fail("a run short of the reference passed: %r" % (r.stdout + r.stderr))
    print("check_compare_curves: ok")


if __name__ == "__main__":
    main(*sys.argv[1:])
