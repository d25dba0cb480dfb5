#!/usr/bin/env bash
# Installs the Debian 12 packages dmesh needs (only those missing), then configures and builds
# dmesh in Release mode into build/, warnings as errors (DMESH_WERROR). Run as root from
# anywhere. Set DMESH_SANITIZE=ON for an AddressSanitizer/UBSan build.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake make g++ python3 python3-venv time
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  nlohmann-json3-dev catch2 libcli11-dev
  libembree-dev libtbb-dev zlib1g-dev libopenimageio-dev python3-imath openimageio-tools
  clang-format
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDMESH_WERROR=ON -DDMESH_SANITIZE="${DMESH_SANITIZE:-OFF}"
cmake --build build -j"$(nproc)"
