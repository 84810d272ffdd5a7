#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run of the unit tests of dem/ and util/ (and the
# replay of the state-file fuzz corpus) in build-sanitize/ (README "Reliability": why only
# dem/ and util/, the time it adds). Any sanitizer report fails its test; suppressions, for
# code outside this repository only, are in tests/sanitizers/.
# Usage: bash scripts/test-sanitize.sh [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
launcher=()
command -v ccache > /dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
start=$(date +%s)
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Release -DFEDEM_SANITIZE=ON \
  -DFEDEM_WITH_DEALII=OFF "${launcher[@]}" > /dev/null
# only what the tests below need: the dem and util test programs and the corpus replay
for dir in tests/util tests/dem fuzz; do
  cmake --build "build-sanitize/$dir" -j"$(nproc)"
done
built=$(date +%s)
supp=$PWD/tests/sanitizers
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="suppressions=$supp/ubsan.supp:print_stacktrace=1:halt_on_error=1"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 HDF5_USE_FILE_LOCKING=FALSE
status=0
for dir in tests/util tests/dem fuzz; do
  # test_rve_cli (in tests/dem) runs the rve program of lab/ and apps/, not built here
  ctest --test-dir "build-sanitize/$dir" -L unit -E '^test_rve_cli$' --output-on-failure \
    -j2 "$@" || status=1
done
echo "test-sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s"
exit $status
