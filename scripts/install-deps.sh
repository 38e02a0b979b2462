#!/usr/bin/env bash
# Installs Caldera's Debian 12 dependencies. Idempotent and quick when they are already present.
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config petsc-dev libeigen3-dev libmetis-dev
          libhdf5-openmpi-dev libgtest-dev libyaml-cpp-dev nlohmann-json3-dev
          python3-h5py python3-matplotlib python3-numpy python3-yaml hdf5-tools)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
