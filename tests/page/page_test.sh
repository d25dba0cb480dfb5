#!/usr/bin/env bash
# viewer.html in headless Chromium (software WebGL, SwiftShader): the page `dmesh run` wrote for
# the Cornell box (left by the gltf_export test in GLTF_DIR) opens from file:// with no console
# error; at the scene's camera it matches `dmesh view` of the same solution within 3% (mean
# absolute difference of relative luminance over the non-emitter pixels, shaded and flat);
# every toggle changes the picture, the mesh-edge mode shows the curve colours, the exposure
# slider scales the luminance, and orbit, zoom and walk move the camera, which "reset camera"
# brings back. Then the same for the page of `dmesh compare` on cube-on-floor, with its switch
# between the uniform and the discontinuity mesh.
# Usage: page_test.sh DMESH SOURCE_DIR GLTF_DIR OUT [CHROMIUM]
set -euo pipefail
dmesh=$1
src=$2
in=$3
out=$4
chromium=${5:-chromium}
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
page=$in/run/viewer.html
test -s "$page"
# dmesh export writes the page beside the .glb.
test -s "$in/export.html"
grep -q '^window.dmeshData = {"title":"export",' "$in/export.html"

# The same solution and camera through dmesh's own renderer.
"$dmesh" view "$in/run/solved.ply" -o "$out/view-shaded.png" --mode shaded -q
"$dmesh" view "$in/run/solved.ply" -o "$out/view-flat.png" --mode flat -q
read -r W H < <(python3 -c 'import json, sys
print(*json.load(open(sys.argv[1]))["view"]["camera"]["size"])' "$in/run/report.json")

node_flags=()
node -e 'process.exit(typeof WebSocket === "undefined" ? 1 : 0)' ||
  node_flags=(--experimental-websocket)
node "${node_flags[@]}" "$here/shoot.js" "$chromium" "$page" "$W" "$H" \
  "#ui=0=$out/shaded.png" \
  "#mode=flat&ui=0=$out/flat.png" \
  "#mode=wire&ui=0=$out/wire.png" \
  "#exposure=-1&ui=0=$out/exposure-1.png" \
  "#mode=shaded&ui=0=$out/start.png" \
  "!drag:120,40=$out/orbit.png" \
  "!click:reset=$out/reset.png" \
  "!wheel:-300=$out/zoom.png" \
  "!click:reset=$out/reset-zoom.png" \
  "!key:KeyW:800=$out/walk.png"

o=$out
# Every check in one run (each image is decoded once); it fails if any fails.
python3 "$here/compare_png.py" \
  luminance "$o/shaded.png" "$o/view-shaded.png" 0.03 -- \
  luminance "$o/flat.png" "$o/view-flat.png" 0.03 -- \
  `# each toggle changes the picture; the exposure slider halves the luminance at -1 stop` \
  differ "$o/shaded.png" "$o/flat.png" 0.5 -- \
  differ "$o/shaded.png" "$o/wire.png" 5 -- \
  ratio "$o/exposure-1.png" "$o/shaded.png" 0.45 0.55 -- \
  `# the mesh edges: D0 magenta, EV/VE yellow, refinement grey, the sRGB codes of dmesh` \
  `# view's overlay colours (1 0 1, 1 0.85 0, 0.35 0.35 0.35), none in the shaded picture` \
  colours "$o/wire.png" ff00ff 50 ffed00 200 a1a1a1 2000 -- \
  colours "$o/shaded.png" ff00ff max:0 ffed00 max:0 -- \
  `# the camera: orbit, zoom and walk move it; reset brings it back` \
  same "$o/start.png" "$o/shaded.png" 0 -- \
  differ "$o/start.png" "$o/orbit.png" 10 -- \
  same "$o/start.png" "$o/reset.png" 0.05 -- \
  differ "$o/start.png" "$o/zoom.png" 5 -- \
  same "$o/start.png" "$o/reset-zoom.png" 0.05 -- \
  differ "$o/start.png" "$o/walk.png" 5

# The page of dmesh compare: both meshes at the same camera, a switch between them. Each matches
# its tile of side-by-side.png (uniform | discontinuity | reference; the labels at the bottom of
# the tiles left out), and only the discontinuity mesh has curves.
cw=320
ch=240
"$dmesh" compare "$src/scenes/cube-on-floor/cube-on-floor.obj" -q --bounces 0 --samples 20000 \
  --size ${cw}x${ch} -o "$out/compare"
node "${node_flags[@]}" "$here/shoot.js" "$chromium" "$out/compare/viewer.html" $cw $ch \
  "#ui=0=$o/c-start.png" \
  "#mesh=uniform&ui=0=$o/c-uniform.png" \
  "#mesh=discontinuity&ui=0=$o/c-discontinuity.png" \
  "#mesh=uniform&mode=wire&ui=0=$o/c-uniform-wire.png" \
  "#mesh=discontinuity&mode=wire&ui=0=$o/c-discontinuity-wire.png"
side=$out/compare/side-by-side.png
python3 "$here/compare_png.py" \
  same "$o/c-start.png" "$o/c-discontinuity.png" 0 -- \
  differ "$o/c-uniform.png" "$o/c-discontinuity.png" 0.05 -- \
  luminance "$o/c-uniform.png@0,0,$cw,$((ch - 20))" "$side@0,0,$cw,$((ch - 20))" 0.03 -- \
  luminance "$o/c-discontinuity.png@0,0,$cw,$((ch - 20))" "$side@$cw,0,$cw,$((ch - 20))" 0.03 -- \
  colours "$o/c-uniform-wire.png" ff00ff max:0 ffed00 max:0 -- \
  colours "$o/c-discontinuity-wire.png" ff00ff 5 ffed00 40
echo "viewer page: ok"
