#!/usr/bin/env bash
# Benchmark of the event stage of `dmesh mesh` (critical curves and their visibility clipping)
# on models of growing size.
#
# Writes the scenes of make_event_scenes.py into a temporary folder (eight cubes and a
# tessellated sphere on a floor, and, when Debian's assimp-testmodels package is installed,
# its spider, WusonOBJ and regr01 models on the same floor under the same square light), runs
# `dmesh mesh --no-refine` N times on each and prints one Markdown table: faces, curves (EV,
# VE, EEE), the medians of seconds.events and seconds.clipping from the output JSON, of the
# process's wall clock and of its user CPU time (/usr/bin/time; on a loaded machine the CPU
# time is the steadier measure). A run past --time-limit S is reported as such.
#
# Exit status: 0 when every run succeeded or hit the time limit, 1 when dmesh failed, 2 for a
# bad command line.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tests/bench/bench_events.sh [--runs N] [--time-limit S] [--dmesh PATH] [--keep DIR]

Meshes (--no-refine) eight cubes and a sphere on a floor, and the spider, WusonOBJ and regr01
models of Debian's assimp-testmodels package when it is installed, N times each, and prints a
Markdown table of faces, curves and median seconds (events, clipping, wall, CPU).

Options:
  --runs N         runs per scene (default 3)
  --time-limit S   passed to dmesh (default 600)
  --dmesh PATH     the dmesh binary (default: build/dmesh in the repository root)
  --keep DIR       write the scenes and outputs into DIR and keep them
  -h, --help       this text
EOF
}

script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
me=bench_events.sh
# shellcheck source=tests/bench/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

runs=3
limit=600
dmesh="$root/build/dmesh"
keep=""

while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) bench_need --runs $#
      runs=$2; shift 2 ;;
    --time-limit) bench_need --time-limit $#
      limit=$2; shift 2 ;;
    --dmesh) bench_need --dmesh $#
      dmesh=$2; shift 2 ;;
    --keep) bench_need --keep $#
      keep=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "bench_events.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

bench_positive --runs "$runs"
bench_positive --time-limit "$limit"
bench_tools "$dmesh"
command -v python3 >/dev/null || { echo "bench_events.sh: python3 is required" >&2; exit 1; }

if [[ -n "$keep" ]]; then
  mkdir -p "$keep"
  tmp=$(cd "$keep" && pwd)
else
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
fi

# Debian's assimp-testmodels installs its OBJ models here.
models=/usr/share/assimp/models/OBJ
gen=(python3 "$script_dir/make_event_scenes.py" "$tmp/scenes")
scenes=(eight-cubes sphere)
if [[ -f "$models/spider.obj" && -f "$models/WusonOBJ.obj" && -f "$models/regr01.obj" ]]; then
  gen+=(--model "spider=$models/spider.obj" --model "wuson=$models/WusonOBJ.obj"
        --model "regr01=$models/regr01.obj:z")
  scenes+=(spider regr01 wuson)
else
  echo "bench_events.sh: assimp-testmodels not installed ($models): only the generated scenes" >&2
fi
"${gen[@]}"

for name in "${scenes[@]}"; do
  for ((i = 1; i <= runs; i++)); do
    dir="$tmp/out/$name/$i"
    mkdir -p "$dir"
    echo "bench: $name run $i/$runs" >&2
    status=0
    /usr/bin/time -f '%e %U' -o "$dir/time" \
      "$dmesh" mesh "$tmp/scenes/$name.obj" -o "$dir/OUT.obj" --no-refine -q --time-limit "$limit" \
      >"$dir/stdout" 2>"$dir/stderr" || status=$?
    echo "$status" >"$dir/status"
    if [[ $status -ne 0 && $status -ne 4 ]]; then
      echo "bench_events.sh: dmesh failed on $name (run $i, exit $status):" >&2
      tail -n 20 "$dir/stderr" >&2 || true
      exit 1
    fi
  done
done

python3 - "$tmp" "$runs" "$limit" "$(nproc)" "${scenes[@]}" <<'PY'
import json, os, statistics, sys

tmp, runs, limit, nproc = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
scenes = sys.argv[5:]
rows = []
for name in scenes:
    with open(os.path.join(tmp, "scenes", name + ".obj")) as f:
        faces = sum(1 for line in f if line.startswith("f "))
    ev, clip, wall, cpu, curves, limited = [], [], [], [], None, 0
    for i in range(1, runs + 1):
        d = os.path.join(tmp, "out", name, str(i))
        with open(os.path.join(d, "time")) as f:
            last = [l for l in f.read().split("\n") if l.strip()][-1].split()
        wall.append(float(last[0]))
        cpu.append(float(last[1]))
        with open(os.path.join(d, "status")) as f:
            if f.read().strip() == "4":
                limited += 1
                continue
        with open(os.path.join(d, "OUT.json")) as f:
            j = json.load(f)
        ev.append(float(j["seconds"]["events"]))
        clip.append(float(j["seconds"].get("clipping", 0.0)))
        c = j["curves"]
        curves = (c["ev"], c["ve"], c["eee"])
    med = lambda v: "%.2f" % statistics.median(v) if v else "-"
    rows.append([name, str(faces),
                 " / ".join(map(str, curves)) if curves else "-",
                 med(ev), med(clip), med(wall), med(cpu),
                 ("%d of %d past %s s" % (limited, runs, limit)) if limited else ""])

header = ["scene", "faces", "curves ev / ve / eee", "events s", "clipping s", "wall s",
          "cpu s", "time limit"]
print("| " + " | ".join(header) + " |")
print("|" + "|".join(["---", "---:", "---:", "---:", "---:", "---:", "---:", "---"]) + "|")
for r in rows:
    print("| " + " | ".join(r) + " |")
print()
print("Medians over %d run%s of dmesh mesh --no-refine; events s and clipping s from the output "
      "JSON, wall s and cpu s (user) of the whole process. nproc %s." %
      (runs, "" if runs == 1 else "s", nproc))
PY
