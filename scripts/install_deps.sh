#!/usr/bin/env bash
# Debian 12 packages granseg needs to build, test and plot. Idempotent.
set -euo pipefail
packages=(
  build-essential cmake
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libboost-dev libgtest-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy python3-scipy python3-pytest
  pybind11-dev python3-dev
  clang libclang-rt-14-dev
  openmpi-bin libopenmpi-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
