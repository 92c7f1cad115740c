#!/usr/bin/env bash
# Installs the Debian 12 packages grantraj needs, only those missing.
# usage: cmake/install-deps.sh [extra packages...]
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config git ca-certificates
      libeigen3-dev libfftw3-dev libhdf5-dev hdf5-tools libboost-dev libcli11-dev
      libtomlplusplus-dev zlib1g-dev libgtest-dev
      lammps lammps-examples openmpi-bin libopenmpi-dev gzip time python3 python3-numpy python3-h5py python3-matplotlib python3-gsd python3-mdanalysis
      pybind11-dev python3-dev python3-pytest python3-pymbar chromium liggghts "$@")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
