#!/usr/bin/env bash
# Installs every Debian package declash needs to build, test and benchmark (as root, or through sudo).
set -euo pipefail
packages=(
  build-essential cmake ninja-build git
  libeigen3-dev libtbb-dev libhdf5-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libbenchmark-dev
  libzip-dev zlib1g-dev libdeflate-dev
  python3-h5py python3-numpy hdf5-tools
  chromium
  clang libclang-rt-14-dev
  pybind11-dev python3-dev python3-pytest
  nlohmann-json3-dev libpugixml-dev
  libmujoco-dev
  libopenmpi-dev openmpi-bin
)
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${packages[@]}"
