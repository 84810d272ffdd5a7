#!/usr/bin/env bash
# Installs the Debian 12 packages the toolkit needs (run as root).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(
  cmake g++ make clang-format
  libdeal.ii-dev libeigen3-dev libcgal-dev libhdf5-dev libhdf5-openmpi-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  python3-matplotlib python3-numpy python3-h5py
  procps  # pgrep, for the kill harness (tests/faults)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi
