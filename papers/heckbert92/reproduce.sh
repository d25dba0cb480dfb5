#!/usr/bin/env bash
# Regenerates papers/heckbert92: the light leak and shadow leak of a uniform mesh against the
# discontinuity mesh at the same node budget, on the two scenes built for them.
# Usage: papers/heckbert92/reproduce.sh [DMESH_BINARY]   (default: build/dmesh)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
dmesh=$(realpath "${1:-$root/build/dmesh}")  # absolute: compare runs from the root
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for scene in wall-light-leak panel-shadow-leak; do
  for bounces in 0 100; do
    out="$work/$scene-b$bounces"
    (cd "$root" && "$dmesh" compare "scenes/$scene/$scene.obj" -o "$out" --bounces "$bounces" --size 256x256 -q)
    cp "$out/compare.md" "$here/$scene-b$bounces.md"
    cp "$out/compare.json" "$here/$scene-b$bounces.json"
  done
  # Images of the direct-light comparison, reduced for the README.
  oiiotool --nosoftwareattrib "$work/$scene-b0/side-by-side.png" --resize 576x384 -o "$here/$scene-side-by-side.png"
  oiiotool --nosoftwareattrib "$work/$scene-b0/error-uniform.png" "$work/$scene-b0/error-discontinuity.png" \
    --mosaic 2x1 --resize 384x192 -o "$here/$scene-error.png"
done
echo "papers/heckbert92 regenerated"
