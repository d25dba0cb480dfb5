#!/usr/bin/env bash
# Command-line test of scene input through Assimp and of scenes from several files: a glTF copy
# of the Cornell box renders as the OBJ does; real models of assimp-testmodels, lit by a second
# file, mesh, solve and render; bad files exit 2 naming the file and leave nothing behind.
#
# Usage: tests/assimp/assimp_cli_test.sh DMESH_BINARY REPOSITORY_ROOT ASSIMP_MODELS_DIR
# Prints "ok - NAME" or "not ok - NAME: REASON" per case; exits 1 if any case failed.
set -u
if [[ $# -ne 3 ]]; then
  echo "usage: $0 DMESH_BINARY REPOSITORY_ROOT ASSIMP_MODELS_DIR" >&2
  exit 2
fi
dmesh=$1
root=$2
models=$3
limit=${DMESH_CLI_TIMEOUT:-120}
cornell="$root/scenes/cornell-box/cornell-box.obj"
light="$root/tests/fixtures/assimp/light.obj"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

passed=0
failed=0
ok() { echo "ok - $1"; passed=$((passed + 1)); }
not_ok() { echo "not ok - $1: $2"; failed=$((failed + 1)); }

# run ARGS...: runs dmesh; sets $rc and $err (the standard error file).
run() {
  err="$work/stderr"
  timeout "$limit" "$dmesh" "$@" >"$work/stdout" 2>"$err"
  rc=$?
}

# The mean of an image's R, G and B (oiiotool's statistics).
mean_rgb() {
  oiiotool "$1" --printstats 2>/dev/null | sed -n 's/.*Stats Avg: *\([^ ]*\) \([^ ]*\) \([^ ]*\).*/\1 \2 \3/p' | head -1
}

# ---- the glTF copy of the Cornell box renders as the OBJ ---------------------------------------
mkdir -p "$work/gltf"
python3 "$root/tests/assimp/obj_to_gltf.py" "$cornell" "$work/gltf/cornell.glb"
cp "$root/scenes/cornell-box/camera.json" "$work/gltf/"  # the same camera: beside the first file
opts=(-q --size 64x64 --spp 4 --bounces 2)
run run "$cornell" "${opts[@]}" -o "$work/obj"
rc_obj=$rc
run run "$work/gltf/cornell.glb" "${opts[@]}" -o "$work/glb"
if [[ $rc_obj -ne 0 || $rc -ne 0 ]]; then
  not_ok "Cornell box glTF renders as the OBJ" "exit $rc_obj (OBJ), $rc (glTF): $(head -c 300 "$err")"
else
  a=$(mean_rgb "$work/obj/shaded.exr")
  b=$(mean_rgb "$work/glb/shaded.exr")
  if reason=$(python3 - "$a" "$b" "$work/obj/report.json" "$work/glb/report.json" <<'PY' 2>&1
import json, sys
a = [float(v) for v in sys.argv[1].split()]
b = [float(v) for v in sys.argv[2].split()]
assert len(a) == 3 and len(b) == 3, (a, b)
for x, y in zip(a, b):
    assert x > 0 and abs(x - y) <= 0.01 * x, f"mean colour OBJ {a} glTF {b}"
ro, rg = json.load(open(sys.argv[3])), json.load(open(sys.argv[4]))
assert rg["scene"].endswith("cornell.glb") and rg["scenes"] == [rg["scene"]], rg["scenes"]
po, pg = ro["mesh"]["polygons"], rg["mesh"]["polygons"]
assert po == pg, f"polygons OBJ {po} glTF {pg}"
print(f"mean RGB OBJ {a}, glTF {b}; {po} polygons each")
PY
  ); then ok "Cornell box glTF renders as the OBJ ($reason)"
  else not_ok "Cornell box glTF renders as the OBJ" "$reason"; fi
fi

# ---- real models, lit by a second file ---------------------------------------------------------
for m in glTF2/BoxTextured-glTF-Binary/BoxTextured.glb glTF2/BoxTextured-glTF/BoxTextured.gltf \
         PLY/cube.ply; do
  out="$work/model-$(basename "$m")"
  start=$(date +%s.%N)
  run run "$models/$m" "$light" -q --size 64x64 --spp 1 --bounces 1 -o "$out"
  secs=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$start" "$(date +%s.%N)")
  reason=""
  [[ $rc -eq 0 ]] || reason="exit $rc: $(head -c 300 "$err")"
  for f in mesh.obj solved.ply shaded.png shaded.exr wire.png scene.glb report.json; do
    [[ -z "$reason" && ! -s "$out/$f" ]] && reason="no $f"
  done
  if [[ -z "$reason" ]] && ! python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert j["scenes"] == [sys.argv[2], sys.argv[3]], j["scenes"]
assert j["mesh"]["polygons"] >= 7
' "$out/report.json" "$models/$m" "$light" 2>/dev/null; then reason="report.json scenes or lights wrong"; fi
  if [[ -z "$reason" ]]; then ok "dmesh run $m light.obj (${secs} s)"; else not_ok "dmesh run $m light.obj" "$reason"; fi
done

# ---- a model alone has no light: the merged scene must have one ---------------------------------
run run "$models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb" -q --size 32x32 -o "$work/nolight"
if [[ $rc -eq 2 ]] && grep -q "BoxTextured.glb: no light" "$err" && [[ ! -e "$work/nolight" ]]; then
  ok "a model without a light alone: exit 2, no output"
else not_ok "a model without a light alone" "exit $rc: $(head -c 300 "$err")"; fi

# ---- a corrupt .glb: exit 2, the file named, no output files ------------------------------------
printf 'glTF\002\000\000\000\100\000\000\000garbage' >"$work/corrupt.glb"
for cmd in run mesh compare check; do
  case $cmd in
    mesh) args=(-o "$work/bad-$cmd/out.obj") ;;
    check) args=() ;;
    *) args=(-o "$work/bad-$cmd") ;;
  esac
  mkdir -p "$work/bad-$cmd"
  [[ $cmd == run || $cmd == compare ]] && rmdir "$work/bad-$cmd"
  run "$cmd" "$work/corrupt.glb" -q "${args[@]}"
  left=$(find "$work/bad-$cmd" -mindepth 1 2>/dev/null | head -3)
  if [[ $rc -eq 2 ]] && grep -q "^$work/corrupt.glb: cannot read the model" "$err" && [[ -z "$left" ]]; then
    ok "dmesh $cmd corrupt.glb: exit 2 naming the file, no output"
  else not_ok "dmesh $cmd corrupt.glb" "exit $rc, left '$left': $(head -c 300 "$err")"; fi
done

# ---- two files: an error of the second names the second ----------------------------------------
printf 'v 0 0 0\nv 1 0 0\nf 1 2 7\n' >"$work/second.obj"
run run "$work/gltf/cornell.glb" "$work/second.obj" -q --size 32x32 -o "$work/two"
if [[ $rc -eq 2 ]] && grep -q "^$work/second.obj:3: " "$err" && [[ ! -e "$work/two" ]]; then
  ok "two files: the second file's error names it, with its line"
else not_ok "two files: the second file's error" "exit $rc: $(head -c 300 "$err")"; fi
run mesh "$cornell" "$work/corrupt.glb" -q -o "$work/two.obj"
if [[ $rc -eq 2 ]] && grep -q "^$work/corrupt.glb: " "$err" && [[ ! -e "$work/two.obj" ]]; then
  ok "dmesh mesh OBJ corrupt.glb: names the second file"
else not_ok "dmesh mesh OBJ corrupt.glb" "exit $rc: $(head -c 300 "$err")"; fi

# ---- dmesh mesh and check take several files ---------------------------------------------------
mkdir -p "$work/cube"
run mesh "$models/PLY/cube.ply" "$light" -q -o "$work/cube/mesh.obj"
if [[ $rc -eq 0 ]] && python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert len(j["scenes"]) == 2 and j["scenes"][1].endswith("light.obj") and j["scene"] == j["scenes"][0]
' "$work/cube/mesh.json" 2>/dev/null; then ok "dmesh mesh PLY light.obj: mesh.json lists both scenes"
else not_ok "dmesh mesh PLY light.obj" "exit $rc: $(head -c 300 "$err")"; fi
run check "$models/PLY/cube.ply" "$light" -q --json --segments 50 --samples 50
if [[ $rc -eq 0 ]] && python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["invariants"]["ok"]' "$work/stdout" 2>/dev/null; then
  ok "dmesh check PLY light.obj"
else not_ok "dmesh check PLY light.obj" "exit $rc: $(head -c 300 "$err")"; fi

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
