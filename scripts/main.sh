#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job with its embedded defaults: the
# FE x DEM plane-strain biaxial compression of examples/coupling/biaxial_band.prm (rough
# platens, 8 x 16 Q1 elements with one 100-grain DEM RVE each, mu = 0.5, 5 % axial strain
# through the peak into softening; the peak
# and the band are measured when they occur: coupling/README.md, "Shear band example").
# Results in results/fedem/: VTU/PVD fields, per-point fields (points.pvd, points.h5),
# summary.json (peak, band angle and width), load_displacement.csv, pq_path.csv, the prepared
# RVE templates (templates.h5, reused by the next run) and the PNG plots of
# scripts/plot_fedem.py and scripts/plot_band.py.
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
# a run that ends early (status failed: Newton after the peak) still gets its plots
status=0
build/bin/fedem run examples/coupling/biaxial_band.prm --output-directory results/fedem || status=$?
if /usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1; then
  /usr/bin/python3 scripts/plot_fedem.py results/fedem \
    --reference examples/coupling/biaxial_band/load_displacement.csv
else
  echo "main.sh: /usr/bin/python3 with matplotlib not found; no PNG plots (the data are complete)"
fi
exit $status
