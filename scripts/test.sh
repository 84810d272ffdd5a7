#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the default test suite (everything but
# the tests labelled slow). Usage: bash scripts/test.sh [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 HDF5_USE_FILE_LOCKING=FALSE
ctest --test-dir build -LE slow --output-on-failure -j2 "$@"
