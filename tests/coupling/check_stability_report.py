#!/usr/bin/env python3
"""The committed stability report is the assembly of its committed parts
(scripts/stability_report.py --check on examples/stability), and the check can fail: a copy
of the directory with its own report assembled passes, and fails once its through-peak part
gained a line.

usage: check_stability_report.py SCRIPT DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile


def main(script, directory):
    r = subprocess.run([sys.executable, script, directory, "--check"], capture_output=True,
                       text=True)
    sys.stdout.write(r.stdout + r.stderr)
    if r.returncode != 0:
        sys.exit(1)
    with tempfile.TemporaryDirectory() as tmp:
        copy = os.path.join(tmp, "stability")
        shutil.copytree(directory, copy, ignore=shutil.ignore_patterns("runs", "*.h5", "*.png"))
        # the copy's own report (it names its directory), up to date before the change
        for args in ([script, copy], [script, copy, "--check"]):
            r = subprocess.run([sys.executable] + args, capture_output=True, text=True)
            if r.returncode != 0:
                print("check_stability_report: %s failed on the copy: %s" % (args, r.stdout))
                sys.exit(1)
        with open(os.path.join(copy, "through_peak", "through_peak.md"), "a") as f:
            f.write("\na line the report does not hold\n")
        r = subprocess.run([sys.executable, script, copy, "--check"], capture_output=True,
                           text=True)
        if r.returncode == 0:
            print("check_stability_report: a changed part passed the check")
            sys.exit(1)
    print("check_stability_report: up to date, and a changed part is caught")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: check_stability_report.py SCRIPT DIR")
    main(sys.argv[1], sys.argv[2])
