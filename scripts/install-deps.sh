#!/usr/bin/env bash
# Installs flexplan's build and run dependencies from Debian 12 packages.
# Used by both README commands and by .ci/run, so a fresh machine needs nothing else.
set -euo pipefail

packages=(
  cmake g++ pkg-config
  libeigen3-dev libsundials-dev coinor-libipopt-dev libnlopt-cxx-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  pybind11-dev python3-dev python3-numpy python3-matplotlib
  gnuplot-nox ninja-build
  liborocos-kdl-dev
  libpagmo-dev libopenmpi-dev openmpi-bin
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
