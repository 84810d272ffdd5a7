#!/bin/bash
# Write failures in the output directory (not only the checkpoint): the tiny run (linear
# elastic: no RVE to prepare) with
#   summary    the summary.json write failing half-way (FEDEM_FAULT_WRITE=summary.json:1),
#              in a directory holding the complete summary.json of an earlier run;
#   csv        the 4th write of load_displacement.csv failing (injected);
#   pvd        the 3rd write of solution.pvd failing (injected);
#   full       load_displacement.csv a link to /dev/full (a real "no space left on device");
#   notadir    the output directory a regular file.
# Each run must end by itself (no signal) with a non-zero exit and a message naming the file,
# leave no temporary file and no summary.json (the mark of a finished run: it is written
# last and atomically). A control run without a fault must pass the same checks reversed.
# Usage: output_write_failure.sh FEDEM PRM OUT
set -u
fedem=$1 prm=$2 out=$3
fail() { echo "output_write_failure: $*" >&2; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
out=$(cd "$out" && pwd)
{ cat "$prm"; printf 'subsection Material\n  set Type = linear elastic\nend\n'; } > "$out/elastic.prm"

"$fedem" run "$out/elastic.prm" --output-directory "$out/control" > "$out/control.log" 2>&1 ||
  fail "control run failed: $(tail -3 "$out/control.log")"
[ -s "$out/control/summary.json" ] || fail "control run wrote no summary.json"

# check CASE DIR FILE: the run of CASE in DIR failed cleanly, naming FILE
check() {
  local name=$1 dir=$2 file=$3 rc=$4
  [ "$rc" -lt 128 ] || fail "$name: ended by signal $((rc - 128))"
  [ "$rc" -ne 0 ] || fail "$name: exited 0"
  grep -q "$file" "$out/$name.log" ||
    fail "$name: the message does not name '$file': $(tail -3 "$out/$name.log")"
  [ -e "$dir/summary.json" ] && fail "$name: a summary.json is left in $dir"
  if [ -d "$dir" ]; then
    left=$(find "$dir" -name '*.tmp' | head -3)
    [ -n "$left" ] && fail "$name: temporary files left behind: $left"
  fi
  echo "$name: exit $rc: $(grep -m1 -F "$file" "$out/$name.log")"
}

run() { # run CASE DIR [ENV...]: the elastic run into DIR
  local name=$1 dir=$2
  shift 2
  env "$@" "$fedem" run "$out/elastic.prm" --output-directory "$dir" > "$out/$name.log" 2>&1
}

mkdir -p "$out/summary" && cp "$out/control/summary.json" "$out/summary/"
run summary "$out/summary" FEDEM_FAULT_WRITE=summary.json:1
check summary "$out/summary" "cannot write '$out/summary/summary.json'" $?

run csv "$out/csv" FEDEM_FAULT_WRITE=load_displacement.csv:4
check csv "$out/csv" "cannot write '$out/csv/load_displacement.csv'" $?

run pvd "$out/pvd" FEDEM_FAULT_WRITE=solution.pvd:3
check pvd "$out/pvd" "cannot write '$out/pvd/solution.pvd'" $?

if [ -w /dev/full ]; then
  mkdir -p "$out/full" && ln -s /dev/full "$out/full/load_displacement.csv"
  run full "$out/full"
  check full "$out/full" "cannot write '$out/full/load_displacement.csv': No space left" $?
else
  echo "full: skipped (no /dev/full)"
fi

touch "$out/notadir"
run notadir "$out/notadir"
check notadir "$out/notadir/x" "$out/notadir" $?
echo "output write failures: every run ended with a message naming the file, no summary.json"
