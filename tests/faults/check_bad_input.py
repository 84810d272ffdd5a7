#!/usr/bin/python3
"""Runs one case of the bad-input corpus (bad_input.table) and checks how it ends.

Usage: check_bad_input.py TABLE CASE --fedem F --rve R --replay P --prm TINY --state STATE
                          --checkpoint CHECKPOINT --dem-checkpoint CHECKPOINT --work DIR

A case passes when the command exits with the expected code (never by a signal, within its
timeout), its stderr contains every expected text (the entry, the value, the allowed range)
and, for a refused input, the output directory holds no summary.json (no output that looks
complete). Control cases (exit code 0) show that the unmutated file is accepted.

Table columns, separated by " | ":
  name | file | prm edits | command | exit code | expected texts (separated by " ;; ")
file: "-" (none), "text ESCAPED" (the bytes, Python escapes), "random N SEED",
  "corpus NAME" (a file of the fuzz corpus of checkpoints, found by the fuzzer),
  "checkpoint MUTATION", "dem_checkpoint MUTATION" or "state MUTATION" (a copy of the good
  file, mutated: "copy", "zero", "truncate FRACTION", "flip FRACTION", "dir", "version V",
  "missing"); a trailing "as EXT" names the file input.EXT (default .h5 for the copies,
  .prm otherwise).
prm edits: "-" or edits of the tiny coupled .prm separated by " && ": "Section/Entry = value"
  (replaces or adds the entry), "+ ESCAPED" (text appended), "= ESCAPED" (the whole file).
command: fedem|rve|replay and arguments; {in} is the file, {prm} the edited .prm, {out} the
  output directory, {checkpoint} the good checkpoint (linear elastic), {dem_checkpoint} the
  good checkpoint with DEM RVE states, {work} the case's scratch directory. The same
  placeholders may appear in the expected texts.
"""
import argparse
import codecs
import os
import random
import re
import shutil
import subprocess
import sys


def unescape(text):
    return codecs.escape_decode(text.encode())[0]


def read_table(path):
    rows = {}
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            fields = [x.strip() for x in line.split(" | ")]
            if len(fields) != 6:
                raise SystemExit(f"{path}:{n}: {len(fields)} fields, expected 6")
            rows[fields[0]] = fields
    return rows


def edit_prm(text, section_entry, value):
    """Replaces `set Entry = ...` inside `subsection Section`, or adds the entry."""
    section, entry = section_entry.rsplit("/", 1)
    lines = text.split("\n")
    inside = False
    for i, line in enumerate(lines):
        s = line.strip()
        if s == f"subsection {section}":
            inside = True
        elif inside and s == "end":
            lines.insert(i, f"  set {entry} = {value}")
            return "\n".join(lines)
        elif inside and re.match(rf"set\s+{re.escape(entry)}\s*=", s):
            lines[i] = f"  set {entry} = {value}"
            return "\n".join(lines)
    return text + f"\nsubsection {section}\n  set {entry} = {value}\nend\n"


def mutate(source, mutation, target, kind):
    words = mutation.split()
    what = words[0]
    if what == "missing":
        return
    if what == "dir":
        os.makedirs(target)
        return
    data = open(source, "rb").read()
    if what == "copy":
        pass
    elif what == "zero":
        data = b""
    elif what == "truncate":
        data = data[: int(len(data) * float(words[1]))]
    elif what == "flip":
        at = int(len(data) * float(words[1]))
        data = data[:at] + bytes([data[at] ^ 0x10]) + data[at + 1 :]
    elif what == "version":
        # the user block (state: version 1, checkpoint: version 2) is plain text outside the
        # hashed bytes
        data = re.sub(rb"format_version [0-9]+\n", f"format_version {words[1]}\n".encode(), data,
                      count=1)
    else:
        raise SystemExit(f"unknown mutation '{mutation}'")
    open(target, "wb").write(data)


def main():
    ap = argparse.ArgumentParser()
    for a in ("table", "case"):
        ap.add_argument(a)
    for a in ("--fedem", "--rve", "--replay", "--prm", "--state", "--checkpoint",
              "--dem-checkpoint", "--work"):
        ap.add_argument(a, required=True)
    ap.add_argument("--timeout", type=float, default=50)
    o = ap.parse_args()
    name, file_spec, prm_spec, command, code, expected = read_table(o.table)[o.case]

    work = os.path.abspath(os.path.join(o.work, name))
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "out")
    subst = {
        "{work}": work,
        "{out}": out,
        "{checkpoint}": os.path.abspath(o.checkpoint),
        "{dem_checkpoint}": os.path.abspath(o.dem_checkpoint),
    }

    if file_spec != "-":
        kind, _, rest = file_spec.partition(" ")
        ext = ".h5" if kind in ("state", "checkpoint", "corpus") else ".prm"
        if " as " in rest:
            rest, _, ext = rest.partition(" as ")
            ext = "." + ext
        path = os.path.join(work, "input" + ext)
        if kind == "text":
            open(path, "wb").write(unescape(rest))
        elif kind == "random":
            n, seed = (int(x) for x in rest.split())
            open(path, "wb").write(random.Random(seed).randbytes(n))
        elif kind == "corpus":
            # a file the fuzzer found, kept in the checkpoint corpus beside --checkpoint
            shutil.copyfile(os.path.join(os.path.dirname(o.checkpoint), rest), path)
        elif kind in ("state", "checkpoint", "dem_checkpoint"):
            source = {"state": o.state, "checkpoint": o.checkpoint}.get(kind, o.dem_checkpoint)
            mutate(source, rest, path, "state" if kind == "state" else "checkpoint")
        else:
            raise SystemExit(f"unknown file kind '{kind}'")
        subst["{in}"] = path

    if prm_spec != "-":
        text = open(o.prm, encoding="utf-8").read()
        for edit in prm_spec.split(" && "):
            for k, v in subst.items():
                edit = edit.replace(k, v)
            if edit.startswith("+ "):
                text += unescape(edit[2:]).decode("latin-1")
            elif edit.startswith("= "):
                text = unescape(edit[2:]).decode("latin-1")
            else:
                entry, _, value = edit.partition(" = ")
                text = edit_prm(text, entry, value)
        prm = os.path.join(work, "case.prm")
        open(prm, "wb").write(text.encode("latin-1"))
        subst["{prm}"] = prm

    programs = {"fedem": o.fedem, "rve": o.rve, "replay": o.replay}
    args = command.split()
    args = [programs.get(args[0], args[0])] + args[1:]
    for k, v in subst.items():
        args = [a.replace(k, v) for a in args]
    try:
        r = subprocess.run(args, cwd=work, capture_output=True, timeout=o.timeout)
    except subprocess.TimeoutExpired:
        print(f"{name}: no end within {o.timeout} s: {' '.join(args)}")
        return 1
    err = r.stderr.decode("utf-8", "replace")
    failures = []
    if r.returncode < 0:
        failures.append(f"ended by signal {-r.returncode}")
    elif r.returncode != int(code):
        failures.append(f"exit code {r.returncode}, expected {code}")
    for text in expected.split(" ;; ") if expected != "-" else []:
        for k, v in subst.items():
            text = text.replace(k, v)
        if text not in err:
            failures.append(f"stderr does not name '{text}'")
    if int(code) != 0 and os.path.exists(os.path.join(out, "summary.json")):
        failures.append("a summary.json was written")
    print(f"{name}: {' '.join(args)}\n  exit {r.returncode}; stderr:\n{err.strip()[:3000]}")
    for f in failures:
        print(f"  FAILED: {f}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
