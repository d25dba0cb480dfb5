#!/usr/bin/env bash
# Installs the Debian 12 packages dmesh needs (only those missing), then configures and builds
# dmesh in Release mode into build/, warnings as errors (DMESH_WERROR), and installs the pinned
# Khronos glTF validator (npm) into build/npm for the tests. Run as root from anywhere. Set
# DMESH_SANITIZE=ON for an AddressSanitizer/UBSan build.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake make g++ python3 python3-venv time
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  nlohmann-json3-dev catch2 libcli11-dev
  libembree-dev libtbb-dev zlib1g-dev libopenimageio-dev python3-imath openimageio-tools
  clang-format libtinygltf-dev libassimp-dev assimp-testmodels
)
# Node.js and npm for the glTF validator test (any install that provides both commands will do).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi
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

# The Khronos glTF validator, pinned, for the gltf test (tests/gltf/validate.js).
validator=2.0.0-dev.3.10
installed=$(node -p "require('./build/npm/node_modules/gltf-validator/package.json').version" 2>/dev/null || true)
if [[ $installed != "$validator" ]]; then
  npm install --prefix build/npm --no-audit --no-fund --no-save "gltf-validator@$validator"
fi
