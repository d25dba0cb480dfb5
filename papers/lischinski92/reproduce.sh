#!/usr/bin/env bash
# Regenerates papers/lischinski92: error against node count, discontinuity mesh with a
# posteriori refinement against uniform meshes of 1, 4 and 16 times its nodes.
# Usage: papers/lischinski92/reproduce.sh [DMESH_BINARY]   (default: build/dmesh)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
dmesh=$(realpath "${1:-$root/build/dmesh}")  # absolute: compare runs from the root
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for scene in cornell-box cube-on-floor; do
  out="$work/$scene"
  (cd "$root" && "$dmesh" compare "scenes/$scene/$scene.obj" -o "$out" --bounces 0 --sweep --size 256x256 -q)
  cp "$out/compare.md" "$here/$scene.md"
  cp "$out/compare.json" "$here/$scene.json"
  oiiotool --nosoftwareattrib "$out/error-vs-nodes.png" --resize 480x315 -o "$here/$scene-error-vs-nodes.png"
  oiiotool --nosoftwareattrib "$out/side-by-side.png" --resize 576x384 -o "$here/$scene-side-by-side.png"
done
echo "papers/lischinski92 regenerated"
