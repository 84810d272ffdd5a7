#!/usr/bin/python3
"""The stability report: DIR/stability.md assembled from the reports of the commands that
drive each method to its limit, in this order:

  DIR/limits.md                        rve limits --out DIR
  DIR/through_peak/through_peak.md     fedem through-peak examples/stability/through_peak.prm
                                         --out DIR/through_peak
  DIR/mesh_dependence/mesh_study.md    fedem mesh-study examples/stability/mesh_dependence.prm
                                         --out DIR/mesh_dependence

Each part is copied as its command wrote it, its headings two levels down, under a heading
that names the command; a part that is missing is said to be missing. Nothing is computed
here: regenerate a part with its command, then run this script.

usage: stability_report.py DIR [--check]
  --check: do not write; exit 1 when DIR/stability.md differs from what would be written
  (the committed report is out of date with its parts).
"""
import os
import sys

PARTS = [
    ("limits.md", "The DEM's numerical limits",
     "build/bin/rve limits --out {dir}"),
    ("through_peak/through_peak.md", "The DEM RVE's tangent methods through a peak, and the "
     "onset of localisation against the standalone RVE",
     "build/bin/fedem through-peak examples/stability/through_peak.prm --out {dir}/through_peak"),
    ("mesh_dependence/mesh_study.md", "The band's mesh dependence (local continuum)",
     "build/bin/fedem mesh-study examples/stability/mesh_dependence.prm "
     "--out {dir}/mesh_dependence"),
    ("mesh_dependence_adaptive/mesh_study.md", "The band's mesh dependence with DEM RVEs "
     "(the main job with the adaptive layer)",
     "build/bin/fedem mesh-study examples/stability/mesh_dependence_adaptive.prm "
     "--out {dir}/mesh_dependence_adaptive"),
]


def demoted(text):
    lines = []
    fence = False
    for line in text.splitlines():
        if line.startswith("```"):
            fence = not fence
        if not fence and line.startswith("#"):
            line = "##" + line
        lines.append(line)
    return "\n".join(lines).strip() + "\n"


def display_name(directory):
    """DIR as the commands would name it from the top of the repository (the same text
    whatever the working directory), or as given when it lies outside the repository."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    rel = os.path.relpath(os.path.abspath(directory), root)
    return os.path.normpath(directory) if rel.startswith("..") else rel


def report(directory):
    name = display_name(directory)
    out = ["# Stability: where each method fails\n",
           "The reports of the commands that drive each method to its limit, as they wrote "
           "them (assembled by `scripts/stability_report.py %s`; regenerate a part with its "
           "command, then that script). What they say in words: README.md, \"Where each "
           "method fails\"; how each was run: examples/stability/README.md.\n" % name]
    for k, (path, title, command) in enumerate(PARTS, 1):
        out.append("## %d. %s\n" % (k, title))
        out.append("`%s`\n" % command.format(dir=name))
        full = os.path.join(directory, path)
        if os.path.exists(full):
            with open(full) as f:
                out.append(demoted(f.read()))
        else:
            out.append("Missing: `%s` was not written.\n" % path)
    return "\n".join(out)


def main(argv):
    if not argv or len(argv) > 2 or (len(argv) == 2 and argv[1] != "--check"):
        sys.exit("usage: stability_report.py DIR [--check]")
    directory = argv[0]
    text = report(directory)
    target = os.path.join(directory, "stability.md")
    if len(argv) == 2:
        current = open(target).read() if os.path.exists(target) else ""
        if current != text:
            print("stability_report: %s is out of date with its parts; run "
                  "scripts/stability_report.py %s" % (target, directory))
            sys.exit(1)
        print("stability_report: %s is up to date" % target)
        return
    with open(target, "w") as f:
        f.write(text)
    print("wrote " + target)


if __name__ == "__main__":
    main(sys.argv[1:])
