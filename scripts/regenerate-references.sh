#!/usr/bin/env bash
# Regenerates the committed reference summaries of the regression tests by running their
# .prm files with the built fedem (build/bin/fedem): the fem examples (tests/fem/data) and
# the one-element DEM run (tests/coupling/data). Run it when an algorithm changes on purpose,
# review the diff, and say in the commit why the numbers moved; never edit a reference by hand.
# Usage: bash scripts/regenerate-references.sh [fedem binary]
set -euo pipefail
cd "$(dirname "$0")/.."
fedem=${1:-build/bin/fedem}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { # run PRM REFERENCE
  echo "regenerate-references: $1 -> $2"
  "$fedem" run "$1" --output-directory "$work/out" > "$work/log" 2>&1 ||
    { cat "$work/log"; echo "regenerate-references: $1 failed" >&2; exit 1; }
  cp "$work/out/summary.json" "$2"
  rm -rf "$work/out"
}
for example in biaxial_elastic biaxial_elastoplastic biaxial_hypoplastic footing_elastoplastic; do
  run "examples/fem/$example.prm" "tests/fem/data/$example.summary.json"
done
run tests/coupling/data/one_element_dem.prm tests/coupling/data/one_element_dem.summary.json
run examples/coupling/biaxial_dem.prm tests/coupling/data/biaxial_dem.summary.json
run tests/coupling/data/main_job_reduced.prm tests/coupling/data/main_job_reduced.summary.json
run tests/coupling/data/footing_reduced.prm tests/coupling/data/footing_reduced.summary.json
