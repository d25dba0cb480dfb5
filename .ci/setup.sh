#!/usr/bin/env bash
# Installs the Debian 12 packages dmesh needs (only those missing), the pinned npm packages into
# build/npm (three.js for viewer.html, the Khronos glTF validator for the tests), then configures
# and builds dmesh in Release mode into build/, warnings as errors (DMESH_WERROR). Run as root
# from anywhere. Set DMESH_SANITIZE=ON for an AddressSanitizer/UBSan build.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake make g++ python3 python3-venv time
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  nlohmann-json3-dev catch2 libcli11-dev
  libembree-dev libtbb-dev zlib1g-dev libopenimageio-dev python3-imath openimageio-tools
  clang-format libtinygltf-dev libassimp-dev assimp-testmodels chromium libgoogle-perftools-dev
)
# Node.js and npm for three.js and the glTF validator (any install that provides both will do).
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

# Pinned npm packages, before the build: three.js, which the build inlines into viewer.html
# (viewer/page/), and the Khronos glTF validator for the gltf test (tests/gltf/validate.js).
# One install for both: npm removes from build/npm what a later install does not name.
three=0.187.0
validator=2.0.0-dev.3.10
version_of() {
  node -p "require('./build/npm/node_modules/$1/package.json').version" 2>/dev/null || true
}
if [[ $(version_of three) != "$three" || $(version_of gltf-validator) != "$validator" ]]; then
  npm install --prefix build/npm --no-audit --no-fund --no-save \
    "three@$three" "gltf-validator@$validator"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDMESH_WERROR=ON -DDMESH_SANITIZE="${DMESH_SANITIZE:-OFF}"
cmake --build build -j"$(nproc)"
