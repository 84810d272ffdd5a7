#!/bin/bash
# Full disk during a checkpoint: the tiny run (linear elastic here: no RVE to prepare) with a
# checkpoint after every step, its third checkpoint write failing half-way
# (FEDEM_FAULT_WRITE=checkpoint.h5:3, util/atomic_file.cc). The run must end by itself
# (no signal) with a non-zero exit and a message naming the checkpoint file; no temporary
# file may be left; the previous checkpoint (step 2) must be intact: a restart from it
# finishes number for number like the uninterrupted run (compare_outputs.py).
# Usage: write_failure.sh FEDEM PRM OUT
set -u
fedem=$1 prm=$2 out=$3
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
fail() { echo "write_failure: $*" >&2; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
out=$(cd "$out" && pwd)
{ cat "$prm"; printf 'subsection Material\n  set Type = linear elastic\nend\n'; } > "$out/elastic.prm"

"$fedem" run "$out/elastic.prm" --output-directory "$out/reference" > "$out/reference.log" 2>&1 ||
  fail "uninterrupted run failed: $(tail -3 "$out/reference.log")"

FEDEM_FAULT_WRITE=checkpoint.h5:3 "$fedem" run "$out/elastic.prm" --output-directory "$out/full" \
  > "$out/full.log" 2>&1
rc=$?
[ $rc -lt 128 ] || fail "the run with a failing checkpoint write ended by signal $((rc - 128))"
[ $rc -ne 0 ] || fail "the run with a failing checkpoint write exited 0"
grep -q "cannot write '$out/full/checkpoint.h5'" "$out/full.log" ||
  fail "the message does not name the checkpoint: $(tail -3 "$out/full.log")"
echo "exit $rc: $(grep -m1 "cannot write" "$out/full.log")"
[ -e "$out/full/checkpoint.h5.tmp" ] && fail "the temporary file was left behind"
[ -f "$out/full/summary.json" ] && fail "a summary.json was written by the failed run"

{ cat "$out/elastic.prm"; printf 'subsection Checkpoint and output\n  set Restart file = %s\nend\n' \
  "$out/full/checkpoint.h5"; } > "$out/restart.prm"
"$fedem" run "$out/restart.prm" --output-directory "$out/full" > "$out/restart.log" 2>&1 ||
  fail "the restart from the previous checkpoint failed: $(tail -3 "$out/restart.log")"
first=$(grep -o '"first_step": *[0-9]*' "$out/full/summary.json" | grep -o '[0-9]*$')
[ "$first" = 2 ] || fail "the restart began after step ${first:-?}, expected 2"
"$py" "$here/compare_outputs.py" "$out/reference" "$out/full" ||
  fail "the restarted run differs from the uninterrupted one"
echo "previous checkpoint intact (step 2); restarted run identical to the uninterrupted one"
