#!/usr/bin/env bash
# The README's screenshot of the viewer page: `dmesh run` on the Cornell box, then the page in
# mesh-edge mode with its panel, in headless Chromium. Usage: screenshot.sh DMESH OUT.png [WORK]
set -euo pipefail
dmesh=$1
png=$2
here=$(cd "$(dirname "$0")" && pwd)
work=${3:-$(mktemp -d)}
"$dmesh" run "$here/../../scenes/cornell-box/cornell-box.obj" -o "$work/run" -q
node_flags=()
node -e 'process.exit(typeof WebSocket === "undefined" ? 1 : 0)' ||
  node_flags=(--experimental-websocket)
node "${node_flags[@]}" "$here/shoot.js" "${CHROMIUM:-chromium}" "$work/run/viewer.html" 840 512 \
  "#mode=wire=$png"
