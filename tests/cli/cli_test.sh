#!/usr/bin/env bash
# Command-line test of dmesh: exit codes, error messages, no partial output, help texts,
# a successful run, determinism, and reloading the exported OBJ.
#
# Usage: tests/cli/cli_test.sh DMESH_BINARY REPOSITORY_ROOT
# Prints "ok - NAME" or "not ok - NAME: REASON" per case, then "N passed, M failed";
# exits 1 if any case failed. Each dmesh run is bounded by DMESH_CLI_TIMEOUT seconds
# (default 60) and 4 GB of address space.
set -u

if [[ $# -ne 2 ]]; then
  echo "usage: $0 DMESH_BINARY REPOSITORY_ROOT" >&2
  exit 2
fi
dmesh=$1
root=$2
if [[ ! -x "$dmesh" || -d "$dmesh" ]]; then
  echo "cli_test.sh: not an executable: $dmesh" >&2
  exit 2
fi
cube="$root/scenes/cube-on-floor/cube-on-floor.obj"
if [[ ! -f "$cube" ]]; then
  echo "cli_test.sh: scene not found: $cube" >&2
  exit 2
fi
limit=${DMESH_CLI_TIMEOUT:-60}

work=$(mktemp -d)
trap 'chattr -i "$work/ro" 2>/dev/null; chmod -R u+w "$work" 2>/dev/null; rm -rf "$work"' EXIT

passed=0
failed=0
ok() { echo "ok - $1"; passed=$((passed + 1)); }
not_ok() { echo "not ok - $1: $2"; failed=$((failed + 1)); }
skip() { echo "ok - $1 # SKIP $2"; }

# run OUTDIR ARGS...: runs dmesh with ARGS; sets $rc, $out (stdout file), $err (stderr file).
run() {
  local dir=$1
  shift
  mkdir -p "$dir"
  out="$dir/.stdout"
  err="$dir/.stderr"
  (ulimit -v 4194304 2>/dev/null; exec timeout -k 5 "$limit" "$dmesh" "$@") >"$out" 2>"$err"
  rc=$?
}

# First line of stderr, for failure reasons.
first_err() { head -n 1 "$err" | cut -c1-200; }

# Lists files named OUT.* (final or temporary) under the given directories.
leftovers() {
  local d
  for d in "$@"; do
    [[ -d "$d" ]] && find "$d" -name 'OUT.*' -print
  done
}

# expect_error NAME CODE SUBSTRING OUTDIR ARGS...: the run exits with CODE, stderr contains
# SUBSTRING, and no OUT.* file exists in OUTDIR (nor in the work directory) afterwards.
expect_error() {
  local name=$1 code=$2 sub=$3 dir=$4
  shift 4
  run "$dir" "$@"
  local left
  left=$(leftovers "$work" | tr '\n' ' ')
  if [[ $rc -ne $code ]]; then
    not_ok "$name" "exit $rc, expected $code (stderr: $(first_err))"
  elif ! grep -qF -- "$sub" "$err"; then
    not_ok "$name" "stderr does not contain '$sub' (stderr: $(first_err))"
  elif [[ -n "$left" ]]; then
    not_ok "$name" "output files left behind: $left"
  else
    ok "$name"
  fi
  rm -rf "$dir"
  find "$work" -name 'OUT.*' -delete 2>/dev/null
}

# ---- fixtures --------------------------------------------------------------------------
fx="$work/fixtures"
mkdir -p "$fx"
: >"$fx/empty.obj"
cat >"$fx/bad.obj" <<'EOF'
# a vertex coordinate that is not a number, at line 3
v 0 0 0
v 1 zz 0
v 0 1 0
f 1 2 3
EOF
cat >"$fx/range.obj" <<'EOF'
# face index 7 with 3 vertices defined, at line 5
v 0 0 0
v 1 0 0
v 0 1 0
f 1 2 7
EOF
cat >"$fx/nolight.mtl" <<'EOF'
newmtl floor
Kd 0.5 0.5 0.5
Ke 0 0 0
EOF
cat >"$fx/nolight.obj" <<'EOF'
# a floor and a square above it, no material emits
mtllib nolight.mtl
usemtl floor
v -5 0 -5
v -5 0 5
v 5 0 5
v 5 0 -5
f 1 2 3 4
v 1 3 0
v 2 3 0
v 2 3 1
v 1 3 1
f 5 6 7 8
EOF
mkdir -p "$fx/adir.obj"

# ---- bad input: exit 2 ------------------------------------------------------------------
missing="$work/no-such-dir/missing.obj"
expect_error "missing scene file" 2 "cannot open" "$work/o" mesh "$missing" -o "$work/o/OUT.obj"
# the message must also name the file
run "$work/o" mesh "$missing" -o "$work/o/OUT.obj"
if [[ $rc -eq 2 ]] && grep -qF -- "$missing" "$err"; then
  ok "missing scene file: message names the path"
else
  not_ok "missing scene file: message names the path" "exit $rc, stderr: $(first_err)"
fi
rm -rf "$work/o"

expect_error "directory as scene" 2 "adir.obj" "$work/o" mesh "$fx/adir.obj" -o "$work/o/OUT.obj"
expect_error "empty scene file" 2 "no faces" "$work/o" mesh "$fx/empty.obj" -o "$work/o/OUT.obj"
expect_error "malformed vertex at line 3" 2 "bad.obj:3:" "$work/o" \
  mesh "$fx/bad.obj" -o "$work/o/OUT.obj"
expect_error "face index out of range at line 5" 2 "range.obj:5:" "$work/o" \
  mesh "$fx/range.obj" -o "$work/o/OUT.obj"
expect_error "scene with no light" 2 "no light" "$work/o" mesh "$fx/nolight.obj" -o "$work/o/OUT.obj"

# ---- output errors: exit 3 --------------------------------------------------------------
expect_error "output in a missing directory" 3 "cannot write" "$work/o" \
  mesh "$cube" -q -o "$work/o/missing-dir/OUT.obj"

# Read-only for everyone: mode 555, and for root (whom modes do not stop) the immutable
# attribute where the file system has it.
ro="$work/ro"
mkdir -p "$ro"
chmod 555 "$ro"
readonly_ok=1
if [[ $(id -u) -eq 0 ]]; then
  chattr +i "$ro" 2>/dev/null && ! touch "$ro/probe" 2>/dev/null || readonly_ok=0
fi
if [[ $readonly_ok -eq 1 ]]; then
  expect_error "output in a read-only directory" 3 "cannot write" "$work/o" mesh "$cube" -q -o "$ro/OUT.obj"
else
  skip "output in a read-only directory" "running as root on a file system without chattr +i"
fi

# Output paths are checked before any work: boxes-100 takes many seconds to mesh, a bad output
# path must stop it at once, name the path, and leave nothing (not even a folder) behind.
boxes="$root/scenes/boxes-100/boxes-100.obj"
# expect_fast_error NAME SUBSTRING PATH_THAT_MUST_NOT_EXIST ARGS...: exit 3 within 2 s.
expect_fast_error() {
  local name=$1 sub=$2 absent=$3
  shift 3
  local t0=$(date +%s%N)
  run "$work/o" "$@"
  local ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  if [[ $rc -ne 3 ]]; then
    not_ok "$name" "exit $rc, expected 3 (stderr: $(first_err))"
  elif ! grep -qF -- "$sub" "$err"; then
    not_ok "$name" "stderr does not contain '$sub' (stderr: $(first_err))"
  elif (( ms > 2000 )); then
    not_ok "$name" "took $ms ms: the output was not checked before the work"
  elif [[ -n "$absent" && -e "$absent" ]]; then
    not_ok "$name" "$absent was created"
  elif [[ -n "$(leftovers "$work")" ]]; then
    not_ok "$name" "output files left behind"
  else
    ok "$name"
  fi
  rm -rf "$work/o"
}
expect_fast_error "mesh: a missing output folder fails before meshing" \
  "cannot write $work/nowhere/deeper/OUT.obj: folder $work/nowhere/deeper does not exist" \
  "$work/nowhere" mesh "$boxes" -q -o "$work/nowhere/deeper/OUT.obj"
mkdir -p "$work/isdir/taken.obj"
expect_fast_error "mesh: an output that is a folder fails before meshing" \
  "cannot write $work/isdir/taken.obj: it is a folder" "" mesh "$boxes" -q -o "$work/isdir/taken.obj"
rm -rf "$work/isdir"
expect_fast_error "run: an output folder under a file fails before any work" \
  "cannot write $fx/empty.obj/out: $fx/empty.obj is not a folder" "" \
  run "$boxes" -q -o "$fx/empty.obj/out"
expect_fast_error "compare: an output folder under a file fails before any work" \
  "cannot write $fx/empty.obj/a/b: $fx/empty.obj is not a folder" "" \
  compare "$boxes" -q -o "$fx/empty.obj/a/b"
if [[ $readonly_ok -eq 1 ]]; then
  expect_fast_error "mesh: a read-only output folder fails before meshing" \
    "cannot write $ro/OUT.obj: folder $ro is not writable" "" mesh "$boxes" -q -o "$ro/OUT.obj"
  expect_fast_error "run: a new folder in a read-only folder fails before any work" \
    "cannot write $ro/new/out: folder $ro is not writable" "$ro/new" run "$boxes" -q -o "$ro/new/out"
  expect_fast_error "compare: a read-only output folder fails before any work" \
    "cannot write $ro: folder $ro is not writable" "" compare "$boxes" -q -o "$ro"
else
  skip "a read-only output folder fails before any work" "running as root without chattr +i"
fi
if [[ -n "$(ls -A "$ro" 2>/dev/null)" ]]; then
  not_ok "output checks leave no probe file" "left in $ro: $(ls -A "$ro")"
else
  ok "output checks leave no probe file"
fi
chattr -i "$ro" 2>/dev/null || true
chmod 755 "$ro" 2>/dev/null
rm -rf "$ro"
# A run that fails on its input leaves no output folder behind.
run "$work/rb" run "$fx/bad.obj" -q -o "$work/rb/new/out"
if [[ $rc -eq 2 && ! -e "$work/rb/new" ]]; then
  ok "run: bad input leaves no output folder"
else
  not_ok "run: bad input leaves no output folder" "exit $rc (stderr: $(first_err)); $(ls "$work/rb" | tr '\n' ' ')"
fi
rm -rf "$work/rb"

# ---- bad command line: exit 1 -----------------------------------------------------------
expect_error "unknown option" 1 "unknown option --no-such-option" "$work/o" \
  mesh "$cube" --no-such-option -o "$work/o/OUT.obj"
expect_error "no -o" 1 "--output is required" "$work/o" mesh "$cube"

# ---- help texts -------------------------------------------------------------------------
run "$work/h" --help
if [[ $rc -ne 0 ]]; then
  not_ok "dmesh --help" "exit $rc, expected 0"
elif ! grep -qF "Exit codes" "$out"; then
  not_ok "dmesh --help" "standard output does not list 'Exit codes'"
else
  ok "dmesh --help"
fi

run "$work/h" mesh --help
reason=""
if [[ $rc -ne 0 ]]; then
  reason="exit $rc, expected 0"
else
  for opt in --output --max-edge --max-edge-rel --min-angle --no-refine --max-curves \
             --max-vertices --no-check --quiet --help "Exit codes"; do
    grep -qF -- "$opt" "$out" || reason+="'$opt' not mentioned; "
  done
  # Every option taking a value states its default: its help line, or a continuation line
  # (indented, not starting with '-') right after it, contains "default".
  for opt in --max-edge --max-edge-rel --min-angle --max-curves --max-vertices; do
    if ! awk -v o="$opt" '
        $1 == o { on = 1; if (/default/) found = 1; next }
        on && /^[[:space:]]+[^-[:space:]]/ { if (/default/) found = 1; next }
        { on = 0 }
        END { exit !found }' "$out"; then
      reason+="'$opt' has no default; "
    fi
  done
fi
if [[ -z "$reason" ]]; then ok "dmesh mesh --help"; else not_ok "dmesh mesh --help" "$reason"; fi
rm -rf "$work/h"

# ---- exit codes: help lists the codes dmesh returns ---------------------------------------
# The "Exit codes" block of a help text (its lines "  CODE  meaning" and their continuations).
exit_block() { awk '/^Exit codes:/ { on = 1; next } on && /^[^ ]/ { on = 0 } on && NF' "$1"; }
run "$work/h" --help
exit_block "$out" >"$work/exit-codes"
listed=$(awk '$1 ~ /^[0-9]+$/ { print $1 }' "$work/exit-codes" | sort -n | tr '\n' ' ')
reason=""
for cmd in mesh solve view run compare check export help; do
  run "$work/h" "$cmd" --help
  if [[ $rc -ne 0 ]]; then
    reason+="dmesh $cmd --help: exit $rc; "
  elif ! diff -q "$work/exit-codes" <(exit_block "$out") >/dev/null; then
    reason+="dmesh $cmd --help lists other exit codes; "
  fi
done
# Each code the command line can return, with a way to get it; 70 (internal error) is a bug in
# dmesh and cannot be provoked from outside.
returned="0"
run "$work/x" mesh "$cube" --no-such-option -o "$work/x/m.obj"; returned+=" $rc"
run "$work/x" mesh "$work/no-such-scene.obj" -q -o "$work/x/m.obj"; returned+=" $rc"
run "$work/x" mesh "$cube" -q -o "$work/x/no-such-dir/m.obj"; returned+=" $rc"
run "$work/x" mesh "$boxes" -q --time-limit 0.3 -o "$work/x/m.obj"; returned+=" $rc"
returned+=" 70"
returned=$(tr ' ' '\n' <<<"$returned" | sort -n | tr '\n' ' ')
[[ "$returned" == "0 1 2 3 4 70 " ]] || reason+="expected exits 0 1 2 3 4, got: $returned; "
[[ "$listed" == "$returned" ]] || reason+="help lists '$listed', the command line returns '$returned'; "
if [[ -z "$reason" ]]; then ok "every exit code in help is returned, and vice versa"
else not_ok "every exit code in help is returned, and vice versa" "$reason"; fi
rm -rf "$work/h" "$work/x" "$work/exit-codes"

# ---- unknown commands and bad values: exit 1, the message names the option -----------------
expect_error "unknown command" 1 "unknown command 'mesj'" "$work/o" mesj "$cube" -o "$work/o/OUT.obj"
expect_error "help on an unknown command" 1 "unknown command 'mesj'" "$work/o" help mesj
expect_error "--min-angle above 20.7" 1 "--min-angle" "$work/o" \
  mesh "$cube" --min-angle 25 -o "$work/o/OUT.obj"
expect_error "--max-edge not a number" 1 "--max-edge: expects a number, got 'abc'" "$work/o" \
  mesh "$cube" --max-edge abc -o "$work/o/OUT.obj"
expect_error "negative --max-vertices" 1 "--max-vertices" "$work/o" \
  mesh "$cube" --max-vertices -5 -o "$work/o/OUT.obj"
expect_error "--threads not a whole number" 1 "--threads" "$work/o" \
  mesh "$cube" --threads 1.5 -o "$work/o/OUT.obj"
expect_error "a second mesh to solve" 1 "unexpected argument" "$work/o" \
  solve "$cube" "$cube" -o "$work/o/OUT.ply"
expect_error "one scene file twice" 2 "is the same file as" "$work/o" \
  mesh "$cube" "$cube" -o "$work/o/OUT.obj"
expect_error "-o without a value" 1 "--output" "$work/o" mesh "$cube" -o
expect_error "a typo is named before a missing option" 1 "unknown option --outptu" "$work/o" \
  mesh "$cube" --outptu "$work/o/OUT.obj"
run "$work/h" --version
if [[ $rc -eq 0 ]] && grep -q "^dmesh [0-9]" "$out"; then ok "dmesh --version"
else not_ok "dmesh --version" "exit $rc"; fi
run "$work/h" help mesh
if [[ $rc -eq 0 ]] && grep -q -- "--max-edge-rel" "$out"; then ok "dmesh help mesh"
else not_ok "dmesh help mesh" "exit $rc"; fi
rm -rf "$work/h"

# ---- a successful run -------------------------------------------------------------------
d1="$work/run1"
run "$d1" mesh "$cube" -q -o "$d1/OUT.obj"
reason=""
if [[ $rc -ne 0 ]]; then
  reason="exit $rc, expected 0 (stderr: $(first_err))"
else
  for f in OUT.obj OUT.mtl OUT.json; do
    [[ -s "$d1/$f" ]] || reason+="$f missing or empty; "
  done
  tmpfiles=$(find "$d1" -name 'OUT.*' ! -name OUT.obj ! -name OUT.mtl ! -name OUT.json | tr '\n' ' ')
  [[ -z "$tmpfiles" ]] || reason+="temporary files left: $tmpfiles; "
  if [[ -z "$reason" ]]; then
    if ! check=$(python3 -c '
import json, sys
with open(sys.argv[1]) as f:
    j = json.load(f)
tj = j["counts"]["t_junctions"]
ok = j["invariants"]["ok"]
problems = []
if tj != 0: problems.append("counts.t_junctions is %r" % (tj,))
if ok is not True: problems.append("invariants.ok is %r" % (ok,))
print("; ".join(problems))
sys.exit(1 if problems else 0)' "$d1/OUT.json" 2>&1); then
      reason="OUT.json: $(echo "$check" | tail -n 1)"
    fi
  fi
fi
if [[ -z "$reason" ]]; then
  ok "cube-on-floor writes OBJ, MTL and a valid JSON"
else
  not_ok "cube-on-floor writes OBJ, MTL and a valid JSON" "$reason"
fi

# ---- determinism: same input, same basename, byte-identical OBJ --------------------------
d2="$work/run2"
run "$d2" mesh "$cube" -q -o "$d2/OUT.obj"
if [[ $rc -ne 0 ]]; then
  not_ok "two runs give byte-identical OBJ files" "second run: exit $rc (stderr: $(first_err))"
elif [[ ! -f "$d1/OUT.obj" ]]; then
  not_ok "two runs give byte-identical OBJ files" "first run wrote no OBJ"
elif ! diffmsg=$(cmp "$d1/OUT.obj" "$d2/OUT.obj" 2>&1); then
  not_ok "two runs give byte-identical OBJ files" "$diffmsg"
else
  ok "two runs give byte-identical OBJ files"
fi

# ---- the exported OBJ loads back ---------------------------------------------------------
# Loaded and meshed without quality refinement: refining a mesh of a mesh (thousands of tiny
# polygons with slivers along shared edges) does not yet finish in reasonable time.
d3="$work/reload"
if [[ -f "$d1/OUT.obj" ]]; then
  run "$d3" mesh "$d1/OUT.obj" -q --no-refine -o "$d3/OUT.obj"
  if [[ $rc -eq 0 ]]; then
    ok "dmesh mesh on its own exported OBJ"
  elif [[ $rc -eq 124 || $rc -eq 137 ]]; then
    not_ok "dmesh mesh on its own exported OBJ" "did not finish in ${limit} s (killed by timeout)"
  else
    not_ok "dmesh mesh on its own exported OBJ" "exit $rc, expected 0 (stderr: $(first_err))"
  fi
else
  not_ok "dmesh mesh on its own exported OBJ" "no exported OBJ from the successful run"
fi

# ---- dmesh solve -----------------------------------------------------------------------
# On the mesh of the successful run: outputs, bad input with its line, usage errors, no
# partial output, and identical results with one and two threads.
ds="$work/solve"
if [[ -f "$d1/OUT.obj" ]]; then
  # Successful solves write solved.*, so that OUT.* files stay the sign of partial output.
  mkdir -p "$ds/mesh"
  sed 's/^mtllib .*/mtllib mesh.mtl/' "$d1/OUT.obj" >"$ds/mesh/mesh.obj"
  cp "$d1/OUT.mtl" "$ds/mesh/mesh.mtl"
  mesh="$ds/mesh/mesh.obj"
  find "$work" -name 'OUT.*' -delete  # the mesh runs' outputs, kept until here
  run "$ds/a" solve "$mesh" -q --threads 1 -o "$ds/a/solved.ply"
  if [[ $rc -ne 0 ]]; then
    not_ok "dmesh solve writes PLY, OBJ and JSON" "exit $rc (stderr: $(first_err))"
  elif [[ ! -s "$ds/a/solved.ply" || ! -s "$ds/a/solved.obj" || ! -s "$ds/a/solved.json" ]]; then
    not_ok "dmesh solve writes PLY, OBJ and JSON" "missing output: $(ls "$ds/a" | tr '\n' ' ')"
  elif ! head -c 200 "$ds/a/solved.ply" | grep -aq "binary_little_endian"; then
    not_ok "dmesh solve writes PLY, OBJ and JSON" "PLY is not binary little endian"
  elif ! python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['converged'] and j['counts']['nodes']>0" "$ds/a/solved.json"; then
    not_ok "dmesh solve writes PLY, OBJ and JSON" "JSON does not report a converged solve"
  else
    ok "dmesh solve writes PLY, OBJ and JSON"
  fi
  run "$ds/b" solve "$mesh" -q --threads 2 -o "$ds/b/solved.ply"
  if [[ $rc -ne 0 ]]; then
    not_ok "dmesh solve: one and two threads give the same PLY" "exit $rc (stderr: $(first_err))"
  elif ! diffmsg=$(cmp "$ds/a/solved.ply" "$ds/b/solved.ply" 2>&1); then
    not_ok "dmesh solve: one and two threads give the same PLY" "$diffmsg"
  else
    ok "dmesh solve: one and two threads give the same PLY"
  fi
  # A mesh file cut in the middle of a face line.
  # A mesh file cut after a face line, then a face with two vertices.
  line=$(grep -n '^f ' "$mesh" | sed -n 10p | cut -d: -f1)
  head -n "$line" "$mesh" | sed 's/^mtllib .*/mtllib cut.mtl/' >"$fx/cut.obj"
  printf 'f 1 2\n' >>"$fx/cut.obj"
  cp "$ds/mesh/mesh.mtl" "$fx/cut.mtl"
  expect_error "solve: a face with two vertices at its line" 2 "cut.obj:$((line + 1)):" "$ds/c" \
    solve "$fx/cut.obj" -o "$ds/c/OUT.ply"
  expect_error "solve: a scene OBJ instead of a mesh" 2 "not a dmesh mesh" "$ds/c" \
    solve "$cube" -o "$ds/c/OUT.ply"
  expect_error "solve: missing mesh file" 2 "cannot open" "$ds/c" \
    solve "$missing" -o "$ds/c/OUT.ply"
  expect_error "solve: output in a missing directory" 3 \
    "cannot write $work/no-such-dir/OUT.ply: folder $work/no-such-dir does not exist" "$ds/c" \
    solve "$mesh" -q -o "$work/no-such-dir/OUT.ply"
  expect_error "solve: --bounces must be a whole number" 1 "--bounces" "$ds/c" \
    solve "$mesh" --bounces 1.5 -o "$ds/c/OUT.ply"
  expect_error "solve: unknown --direct method" 1 "exact or sampled" "$ds/c" \
    solve "$mesh" --direct maybe -o "$ds/c/OUT.ply"
  run "$work/h" solve --help
  if [[ $rc -eq 0 ]] && grep -q -- "--gather-rays" "$out"; then
    ok "dmesh solve --help lists its options"
  else
    not_ok "dmesh solve --help lists its options" "exit $rc"
  fi
else
  not_ok "dmesh solve writes PLY, OBJ and JSON" "no exported OBJ from the successful run"
fi

# ---- dmesh view and dmesh run ---------------------------------------------------------------
if [[ -f "$ds/a/solved.ply" ]]; then
  dv="$work/view"
  run "$dv" view "$ds/a/solved.ply" -q --size 80x60 --spp 1 -o "$dv/shaded.png"
  if [[ $rc -eq 0 && -s "$dv/shaded.png" ]]; then
    ok "dmesh view finds the mesh from the PLY and writes a PNG"
  else
    not_ok "dmesh view finds the mesh from the PLY and writes a PNG" "exit $rc (stderr: $(first_err))"
  fi
  run "$dv" view "$ds/a/solved.ply" -q --size 80x60 --threads 1 -o "$dv/one.exr"
  run "$dv" view "$ds/a/solved.ply" -q --size 80x60 --threads 2 -o "$dv/two.exr"
  if [[ $rc -eq 0 ]] && cmp -s "$dv/one.exr" "$dv/two.exr"; then
    ok "dmesh view: one and two threads give byte-identical EXR files"
  else
    not_ok "dmesh view: one and two threads give byte-identical EXR files" "exit $rc or files differ"
  fi
  expect_error "view: zero field of view" 1 "field of view" "$dv/e" \
    view "$ds/a/solved.ply" --fov 0 -o "$dv/e/OUT.png"
  expect_error "view: eye equal to target" 1 "same point" "$dv/e" \
    view "$ds/a/solved.ply" --eye 1,2,3 --target 1,2,3 -o "$dv/e/OUT.png"
  printf '{"eye": [0, 1, 2], "target": [0, 1, 2]}\n' >"$fx/badcam.json"
  expect_error "view: a camera file with eye equal to target" 2 "badcam.json" "$dv/e" \
    view "$ds/a/solved.ply" --camera "$fx/badcam.json" -o "$dv/e/OUT.png"
  expect_error "view: unwritable image path" 3 \
    "cannot write $work/no-such-dir/OUT.png: folder $work/no-such-dir does not exist" "$dv/e" \
    view "$ds/a/solved.ply" -q --size 40x30 -o "$work/no-such-dir/OUT.png"
  expect_error "view: unsupported image format" 1 ".png or .exr" "$dv/e" \
    view "$ds/a/solved.ply" -o "$dv/e/OUT.jpg"
  expect_error "view: unknown mode" 1 "--mode" "$dv/e" \
    view "$ds/a/solved.ply" --mode fancy -o "$dv/e/OUT.png"
fi

dr="$work/runout"
run "$work/r" run "$cube" -q --size 96x64 --spp 1 -o "$dr"
missing_files=""
for f in mesh.obj mesh.mtl mesh.json solved.ply solved.obj solved.json shaded.png shaded.exr \
         wire.png reference.png error.png scene.glb viewer.html report.json; do
  [[ -s "$dr/$f" ]] || missing_files="$missing_files $f"
done
if [[ $rc -ne 0 ]]; then
  not_ok "dmesh run writes every file" "exit $rc (stderr: $(first_err))"
elif [[ -n "$missing_files" ]]; then
  not_ok "dmesh run writes every file" "missing:$missing_files"
elif ! python3 - "$dr/report.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for stage in ("mesh", "solve", "view"):
    assert j[stage]["seconds"] > 0, stage
assert j["version"] and j["seconds_total"] > 0
assert set(j["view"]["modes"]) == {"shaded", "wire", "reference", "error"}
PY
then
  not_ok "dmesh run writes every file" "report.json lacks stage times"
else
  ok "dmesh run writes every file"
fi
run "$work/r2" run "$cube" -q --fov 0 -o "$work/r2/out"
if [[ $rc -eq 1 && ! -e "$work/r2/out" ]] && grep -q "field of view" "$err"; then
  ok "dmesh run: a bad camera stops before any work or output"
else
  not_ok "dmesh run: a bad camera stops before any work or output" "exit $rc (stderr: $(first_err))"
fi

dc="$work/compare"
run "$work/c" compare "$cube" -q --bounces 0 --samples 20000 --size 64x48 --spp 1 --sweep -o "$dc"
missing_files=""
for f in compare.md compare.json side-by-side.png error-uniform.png error-discontinuity.png \
         error-vs-nodes.png; do
  [[ -s "$dc/$f" ]] || missing_files="$missing_files $f"
done
if [[ $rc -ne 0 ]]; then
  not_ok "dmesh compare writes its table, JSON and images" "exit $rc (stderr: $(first_err))"
elif [[ -n "$missing_files" ]]; then
  not_ok "dmesh compare writes its table, JSON and images" "missing:$missing_files"
elif ! python3 - "$dc/compare.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for mesh in ("uniform", "discontinuity"):
    m = j[mesh]
    for key in ("nodes", "triangles", "seconds", "l1", "rms", "max", "light_leak", "shadow_leak"):
        assert key in m, (mesh, key)
    for key in ("l1", "light_leak", "shadow_leak"):
        assert key in m["d0_band"], (mesh, key)
assert abs(j["uniform"]["nodes"] - j["discontinuity"]["nodes"]) <= 0.05 * j["discontinuity"]["nodes"]
assert j["discontinuity"]["light_leak"] < j["uniform"]["light_leak"]
assert len(j["uniform_sweep"]) == 3
PY
then
  not_ok "dmesh compare writes its table, JSON and images" "compare.json is not as documented"
else
  ok "dmesh compare writes its table, JSON and images"
fi

# ---- dmesh check ------------------------------------------------------------------------
# The completeness oracle: the documented JSON object, the text table, a mesh file as input,
# usage and input errors.
run "$work/chk" check "$cube" -q --json --segments 20 --samples 500
if [[ $rc -ne 0 ]]; then
  not_ok "dmesh check --json prints recall, precision and invariants" "exit $rc (stderr: $(first_err))"
elif ! python3 - "$out" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for part in ("recall", "precision"):
    assert list(j[part]) == ["d0", "ev", "ve", "eee", "all"], (part, list(j[part]))
    for v in j[part].values():
        assert v is None or 0 <= v <= 1, (part, v)
assert j["recall"]["d0"] is not None and j["recall"]["all"] is not None
assert j["invariants"]["ok"] is True
assert j["segments"] == 20 and j["samples"] == 20 * 500
PY
then
  not_ok "dmesh check --json prints recall, precision and invariants" "the JSON is not as documented"
else
  ok "dmesh check --json prints recall, precision and invariants"
fi
run "$work/chk" check "$cube" -q --segments 5 --samples 200
if [[ $rc -eq 0 ]] && grep -q "^type .*recall .*precision" "$out" && grep -q "^invariants: ok" "$out"; then
  ok "dmesh check prints a table and the invariants"
else
  not_ok "dmesh check prints a table and the invariants" "exit $rc (stderr: $(first_err))"
fi
if [[ -s "$ds/mesh/mesh.obj" ]]; then
  run "$work/chk" check "$ds/mesh/mesh.obj" -q --json --segments 5 --samples 200
  if [[ $rc -eq 0 ]] && python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if j["invariants"] is None and j["recall"]["all"] is not None else 1)' "$out"; then
    ok "dmesh check reads a mesh written by dmesh mesh"
  else
    not_ok "dmesh check reads a mesh written by dmesh mesh" "exit $rc (stderr: $(first_err))"
  fi
fi
expect_error "check: --segments 0 is a usage error" 1 "--segments: expects a whole number" "$work/o" \
  check "$cube" --segments 0
expect_error "check: a missing scene" 2 "no-such-scene.obj" "$work/o" check "$work/no-such-scene.obj"

# ---- reports are JSON objects: paths with quotes and backslashes ---------------------------
# The scene and the outputs in folders whose names hold a double quote and a backslash: every
# report is valid JSON and holds the path.
qs="$work/sc\"ene\\dir"
qo="$work/ou\"t\\dir"
mkdir -p "$qs" "$qo"
cp "$cube" "$root/scenes/cube-on-floor/cube-on-floor.mtl" "$qs/"
json_has() {  # json_has FILE KEY SUBSTRING: FILE is valid JSON and FILE[KEY] contains SUBSTRING
  python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if sys.argv[3] in j[sys.argv[2]] else 1)' "$@" 2>/dev/null
}
run "$qo" mesh "$qs/cube-on-floor.obj" -q -o "$qo/mesh.obj"
if [[ $rc -ne 0 ]]; then
  not_ok "mesh: a path with a quote and a backslash in a valid JSON report" "exit $rc (stderr: $(first_err))"
elif ! python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$qo/mesh.json"; then
  not_ok "mesh: a path with a quote and a backslash in a valid JSON report" "mesh.json is not valid JSON"
elif ! json_has "$qo/mesh.json" scene 'sc"ene\dir/cube-on-floor.obj'; then
  not_ok "mesh: a path with a quote and a backslash in a valid JSON report" "mesh.json lacks the scene's path"
else
  ok "mesh: a path with a quote and a backslash in a valid JSON report"
fi
run "$qo" solve "$qo/mesh.obj" -q --bounces 0 -o "$qo/solved.ply"
if [[ $rc -eq 0 ]] && json_has "$qo/solved.json" mesh "mesh.obj"; then
  ok "solve: a folder with a quote and a backslash gives a valid JSON report"
else
  not_ok "solve: a folder with a quote and a backslash gives a valid JSON report" "exit $rc (stderr: $(first_err))"
fi
run "$qo" run "$qs/cube-on-floor.obj" -q --bounces 0 --size 32x24 --spp 1 -o "$qo/run"
if [[ $rc -eq 0 ]] && json_has "$qo/run/report.json" scene "$qs/cube-on-floor.obj"; then
  ok "run: a scene path with a quote and a backslash in a valid report.json"
else
  not_ok "run: a scene path with a quote and a backslash in a valid report.json" "exit $rc (stderr: $(first_err))"
fi
rm -rf "$qs" "$qo"

# ---- resource bounds and warnings ---------------------------------------------------------
# boxes-100 refined to edges of 1/1000 of its size: about 30 s of work (the defaults take 2 s).
slow=(--max-edge-rel 0.001)
expect_error "mesh: --time-limit stops a long run with exit 4 and no output" 4 "time limit" "$work/tl" \
  mesh "$root/scenes/boxes-100/boxes-100.obj" "${slow[@]}" -q --time-limit 1 -o "$work/tl/OUT.obj"

# expect_time_limit NAME LIMIT ARGS...: exit 4 with "time limit of LIMIT s reached during", no
# OUT.* file, within the limit plus 1 s (every stage reports progress often enough), and the
# seconds by stage so far in the message, adding up to the limit (0.9 x to the limit plus 1 s).
expect_time_limit() {
  local name=$1 lim=$2
  shift 2
  local t0=$(date +%s%N)
  run "$work/tl" "$@" --time-limit "$lim"
  local ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  local left
  left=$(leftovers "$work" | tr '\n' ' ')
  if [[ $rc -ne 4 ]]; then
    not_ok "$name" "exit $rc, expected 4 (stderr: $(first_err))"
  elif ! grep -q "time limit of $lim s reached during [a-z]" "$err"; then
    not_ok "$name" "no stage named (stderr: $(first_err))"
  elif (( ms > $(awk -v l="$lim" 'BEGIN { print int(l * 1000) }') + 1000 )); then
    not_ok "$name" "stopped after $ms ms for a limit of $lim s ($(first_err))"
  elif ! sed -n 's/.*seconds by stage: //p' "$err" | awk -v l="$lim" -F', ' '
      { for (i = 1; i <= NF; ++i) { n = split($i, w, " "); t += w[n] } }
      END { exit !(NR == 1 && t >= 0.9 * l && t <= l + 1) }'; then
    not_ok "$name" "the seconds by stage do not add up to the limit ($(first_err))"
  elif [[ -n "$left" ]]; then
    not_ok "$name" "output files left behind: $left"
  else
    ok "$name ($(grep -o 'during [a-z ]*' "$err" | head -1), $ms ms)"
  fi
  rm -rf "$work/tl"
}
expect_time_limit "mesh: --time-limit 0.5 stops within 1 s of the limit" 0.5 \
  mesh "$boxes" "${slow[@]}" -q -o "$work/tl/OUT.obj"
expect_time_limit "mesh: --time-limit 2 stops within 1 s of the limit" 2 \
  mesh "$boxes" "${slow[@]}" -q -o "$work/tl/OUT.obj"
if [[ -s "$ds/mesh/mesh.obj" ]]; then
  expect_time_limit "solve: --time-limit stops the form factors" 1 \
    solve "$ds/mesh/mesh.obj" -q --gather-rays 65536 -o "$work/tl/OUT.ply"
fi
if [[ -f "$ds/a/solved.ply" ]]; then
  expect_time_limit "view: --time-limit stops the rendering" 1 \
    view "$ds/a/solved.ply" -q --mode reference --size 1500x1500 --spp 64 -o "$work/tl/OUT.png"
fi
run "$work/tl" run "$boxes" "${slow[@]}" -q --time-limit 1 -o "$work/tl/out"
if [[ $rc -eq 4 && ! -e "$work/tl/out" ]]; then
  ok "run: --time-limit leaves no output folder"
else
  not_ok "run: --time-limit leaves no output folder" "exit $rc (stderr: $(first_err))"
fi
rm -rf "$work/tl"

# Every second of a run is in a named stage of its report: the stages add up to the whole.
if [[ -s "$d1/OUT.json" || -s "$dr/report.json" ]]; then
  dt="$work/times"
  run "$dt" mesh "$cube" -q -o "$dt/OUT.obj"
  run "$dt" solve "$ds/mesh/mesh.obj" -q -o "$dt/solved.ply"
  if reason=$(python3 - "$dt/OUT.json" "$dt/solved.json" "$dr/report.json" <<'PY' 2>&1
import json, sys
def close(name, parts, whole):
    s = sum(parts)
    # within 5% and 50 ms: what is left is argument parsing and the report itself (and, on
    # a loaded machine, whatever the scheduler takes from those few lines)
    if not (abs(whole - s) <= 0.05 * whole + 0.05):
        sys.exit("%s: stages add up to %.3f s of %.3f s" % (name, s, whole))
mesh = json.load(open(sys.argv[1]))["seconds"]
for k in ("load", "exact_scene", "contacts", "events", "triangulation", "refinement",
          "exchange", "invariants", "nodes", "write", "command"):
    if k not in mesh: sys.exit("OUT.json: seconds.%s missing" % k)
close("dmesh mesh", [v for k, v in mesh.items() if k != "command"], mesh["command"])
solve = json.load(open(sys.argv[2]))["seconds"]
close("dmesh solve", [solve[k] for k in ("read", "setup", "direct", "form_factors",
                                         "iterations", "write")], solve["command"])
run = json.load(open(sys.argv[3]))
close("dmesh run", run["seconds"].values(), run["seconds_total"])
for stage in ("mesh", "solve", "view"):
    close("dmesh run: " + stage, run[stage]["steps"].values(), run[stage]["seconds"])
PY
  ); then
    ok "every second of mesh, solve and run is in a named stage"
  else
    not_ok "every second of mesh, solve and run is in a named stage" "$(echo "$reason" | tail -n 1)"
  fi
  rm -rf "$dt"
fi
expect_error "mesh: an output path under a file" 3 "cannot write" "$work/o" \
  mesh "$cube" -q -o "$fx/empty.obj/OUT.obj"
run "$work/lfa" mesh "$root/tests/fixtures/bad/light-facing-away.obj" -o "$work/lfa/m.obj"
if [[ $rc -eq 0 ]] && grep -q "light-facing-away.obj:13: warning: this light faces away from every receiver" "$err"; then
  ok "a light facing away from everything is a warning with its line"
else
  not_ok "a light facing away from everything is a warning with its line" "exit $rc (stderr: $(first_err))"
fi
if [[ -f "$ds/a/solved.ply" ]]; then
  run "$work/inside" view "$ds/a/solved.ply" --eye 0,0.5,0 --target 1,0.5,0 --size 32x32 --spp 1 -o "$work/inside/in.png"
  if [[ $rc -eq 0 ]] && grep -q "sees mostly back faces" "$err"; then
    ok "a camera inside an object is a warning"
  else
    not_ok "a camera inside an object is a warning" "exit $rc (stderr: $(first_err))"
  fi
fi

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
