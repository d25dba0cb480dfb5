#!/usr/bin/env bash
# viewer.html in headless Chromium (software WebGL, SwiftShader): the page `dmesh run` wrote for
# the Cornell box (left by the gltf_export test in GLTF_DIR) opens from file:// with no console
# error; at the scene's camera it matches `dmesh view` of the same solution within 3% (mean
# absolute difference of relative luminance over the non-emitter pixels, shaded and flat);
# every toggle changes the picture, the mesh-edge mode shows the curve colours, the exposure
# slider scales the luminance, and orbit, zoom and walk move the camera, which "reset camera"
# brings back. Usage: page_test.sh DMESH GLTF_DIR OUT [CHROMIUM]
set -euo pipefail
dmesh=$1
in=$2
out=$3
chromium=${4:-chromium}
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
  "!key:KeyW:400=$out/walk.png"

check() { python3 "$here/compare_png.py" "$@"; }
check luminance "$out/shaded.png" "$out/view-shaded.png" 0.03
check luminance "$out/flat.png" "$out/view-flat.png" 0.03
# Each toggle changes the picture; the exposure slider halves the luminance at -1 stop.
check differ "$out/shaded.png" "$out/flat.png" 0.5
check differ "$out/shaded.png" "$out/wire.png" 5
check ratio "$out/exposure-1.png" "$out/shaded.png" 0.45 0.55
# The mesh edges: D0 magenta, EV/VE yellow, refinement grey, the sRGB codes of dmesh view's
# overlay colours (1 0 1, 1 0.85 0, 0.35 0.35 0.35), none of them in the shaded picture.
check colours "$out/wire.png" ff00ff 50 ffed00 200 a1a1a1 2000
check colours "$out/shaded.png" ff00ff max:0 ffed00 max:0
# The camera: orbit, zoom and walk move it; reset brings it back.
check same "$out/start.png" "$out/shaded.png" 0
check differ "$out/start.png" "$out/orbit.png" 10
check same "$out/start.png" "$out/reset.png" 0.05
check differ "$out/start.png" "$out/zoom.png" 5
check same "$out/start.png" "$out/reset-zoom.png" 0.05
check differ "$out/start.png" "$out/walk.png" 5
echo "viewer page: ok"
