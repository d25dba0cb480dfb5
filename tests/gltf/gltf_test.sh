#!/usr/bin/env bash
# The baked glTF of the Cornell box: `dmesh run` writes scene.glb, `dmesh export` writes the same
# from solved.ply, check_glb.py checks both against the solution, and the files are left in OUT
# for the validator test (validate.js) and the viewer page test (tests/page/page_test.sh). Usage: gltf_test.sh DMESH SOURCE_DIR OUT
set -euo pipefail
dmesh=$1
src=$2
out=$3
rm -rf "$out"
mkdir -p "$out"
"$dmesh" run "$src/scenes/cornell-box/cornell-box.obj" -o "$out/run" -q
test -s "$out/run/scene.glb"
"$dmesh" export "$out/run/solved.ply" -o "$out/export.glb" -q
# An explicit exposure changes the colours only.
"$dmesh" export "$out/run/solved.ply" -o "$out/exposed.glb" --exposure 0 -q
! cmp -s "$out/run/scene.glb" "$out/exposed.glb"
# Not a .glb: a usage error, nothing written.
set +e
"$dmesh" export "$out/run/solved.ply" -o "$out/x.gltf" -q 2>/dev/null
rc=$?
set -e
test "$rc" -eq 1
test ! -e "$out/x.gltf"
# The page beside the .glb: written with it, and checked before any work like it (a folder in
# its place is exit code 3, and neither file appears).
test -s "$out/export.html"
mkdir "$out/blocked.html"
set +e
"$dmesh" export "$out/run/solved.ply" -o "$out/blocked.glb" -q 2>/dev/null
rc=$?
set -e
test "$rc" -eq 3
test ! -e "$out/blocked.glb"
python3 "$(dirname "$0")/check_glb.py" "$out/run" "$out/run/scene.glb"
python3 "$(dirname "$0")/check_glb.py" "$out/run" "$out/export.glb"
echo "gltf: ok"
