#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job with its embedded defaults:
# results in results/demo/ (summary.json, history.csv, snapshots, PNG plots).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p results
build/bin/dem_demo --out results/demo "$@"
