#!/usr/bin/env bash
# Benchmark of re-meshing dmesh's own export: `dmesh mesh SCENE -o first/OUT.obj`, then
# `dmesh mesh first/OUT.obj -o second/OUT.obj` (every exported triangle is a face of the second
# input; coplanar triangles of one material merge back into the scene's polygons).
#
# For each scene (default cube-on-floor and table: axis-aligned, so that the exported triangles
# are exactly coplanar again) it runs both steps N times and prints a
# Markdown table: input faces, polygons, curves per type, triangles and the median wall clock of
# each run, and the ratio second / first.
#
# Exit status: 0 when every run succeeded, 1 when dmesh failed or wrote no JSON, 2 for a bad
# command line.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tests/bench/bench_remesh.sh [--runs N] [--dmesh PATH] [SCENE.obj ...]

Meshes each scene (default scenes/cube-on-floor and scenes/table), meshes the exported
OUT.obj again, N times each, and prints counts and median seconds of both runs.

Options:
  --runs N       runs per scene and step (default 3)
  --dmesh PATH   the dmesh binary (default: build/dmesh in the repository root)
  -h, --help     this text
EOF
}

me=bench_remesh.sh
# shellcheck source=tests/bench/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

runs=3
dmesh="$root/build/dmesh"
scenes=()

while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs)
      bench_need --runs $#
      runs=$2; shift 2 ;;
    --runs=*) runs=${1#--runs=}; shift ;;
    --dmesh)
      bench_need --dmesh $#
      dmesh=$2; shift 2 ;;
    --dmesh=*) dmesh=${1#--dmesh=}; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "bench_remesh.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
    *) scenes+=("$1"); shift ;;
  esac
done

bench_positive --runs "$runs"
bench_tools "$dmesh"
command -v python3 >/dev/null || { echo "bench_remesh.sh: python3 is required" >&2; exit 1; }
if [[ ${#scenes[@]} -eq 0 ]]; then
  scenes=("$root/scenes/cube-on-floor/cube-on-floor.obj" "$root/scenes/table/table.obj")
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run() {  # run INPUT DIR: one `dmesh mesh`, its wall clock in DIR/wall
  local input=$1 dir=$2 status=0 start end
  mkdir -p "$dir"
  start=$(date +%s.%N)
  "$dmesh" mesh "$input" -o "$dir/OUT.obj" -q >"$dir/stdout" 2>"$dir/stderr" || status=$?
  end=$(date +%s.%N)
  if [[ $status -ne 0 || ! -s "$dir/OUT.json" ]]; then
    echo "bench_remesh.sh: dmesh failed on $input (exit $status):" >&2
    tail -n 20 "$dir/stderr" >&2 || true
    exit 1
  fi
  printf '%s %s\n' "$start" "$end" >"$dir/wall"
}

for scene in "${scenes[@]}"; do
  [[ -f "$scene" ]] || { echo "bench_remesh.sh: scene not found: $scene" >&2; exit 1; }
  name=$(basename "$scene" .obj)
  for ((i = 1; i <= runs; i++)); do
    echo "bench: $name run $i/$runs" >&2
    run "$scene" "$tmp/$name/first/$i"
    run "$tmp/$name/first/1/OUT.obj" "$tmp/$name/second/$i"
  done
done

python3 - "$tmp" "$runs" "${scenes[@]}" <<'PY'
import json, os, statistics, sys

tmp, runs, scenes = sys.argv[1], int(sys.argv[2]), sys.argv[3:]

def faces(path):
    with open(path) as f:
        return sum(1 for line in f if line.startswith("f "))

print("| scene | run | input faces | polygons | d0 | ev | ve | eee | triangles | seconds |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for scene in scenes:
    name = os.path.splitext(os.path.basename(scene))[0]
    med = {}
    for step, src in (("first", scene), ("second", os.path.join(tmp, name, "first", "1", "OUT.obj"))):
        walls = []
        for i in range(1, runs + 1):
            with open(os.path.join(tmp, name, step, str(i), "wall")) as f:
                a, b = map(float, f.read().split())
            walls.append(b - a)
        with open(os.path.join(tmp, name, step, "1", "OUT.json")) as f:
            j = json.load(f)
        med[step] = statistics.median(walls)
        c = j["curves"]
        print("| %s | %s | %d | %d | %d | %d | %d | %d | %d | %.2f |" % (
            name, step, faces(src), j["counts"]["polygons"], c["d0"], c["ev"], c["ve"], c["eee"],
            j["counts"]["triangles"], med[step]))
    print("| %s | second / first | | | | | | | | %.2f |" % (name, med["second"] / med["first"]))
print()
print("Medians over %d run%s of the wall clock of each dmesh process." % (runs, "" if runs == 1 else "s"))
PY
