#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job with its embedded defaults: the
# FE x DEM biaxial compression of examples/coupling/biaxial_dem.prm (a DEM RVE at every
# quadrature point). Results in results/fedem/: VTU/PVD fields, summary.json,
# load_displacement.csv, pq_path.csv and the PNG plots of scripts/plot_fedem.py.
# `bash scripts/main.sh demo` runs the DEM demo instead (results/demo/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p results
if [ "${1:-}" = "demo" ]; then
  shift
  build/bin/dem_demo --out results/demo "$@"
  exit 0
fi
build/bin/fedem run examples/coupling/biaxial_dem.prm --output-directory results/fedem
if /usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1; then
  /usr/bin/python3 scripts/plot_fedem.py results/fedem
else
  echo "main.sh: /usr/bin/python3 with matplotlib not found; no PNG plots (the data are complete)"
fi
