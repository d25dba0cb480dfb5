#!/usr/bin/env bash
# Benchmark of `dmesh mesh` on the shipped scenes.
#
# Meshes cube-on-floor, cornell-box, table and boxes-100 N times each and prints
# one Markdown table with the curve counts, the EEE triples considered (computed
# exactly after pruning) and kept (giving a curve), the curve length removed by
# visibility clipping, the medians over the runs of the step times (from the
# output JSON's "seconds" object and "seconds_load"), of the process's wall
# clock and of its peak resident memory (/usr/bin/time -f %M), then whether the
# targets hold: cornell-box under 5 s, boxes-100 under 60 s, peak under 2 GB.
#
# Exit status: 0 when every run succeeded (whether or not the targets hold),
# 1 when dmesh failed or produced an unreadable JSON, 2 for a bad command line.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tests/bench/bench_mesher.sh [--runs N] [--dmesh PATH]

Meshes scenes/cube-on-floor, scenes/cornell-box, scenes/table and scenes/boxes-100
N times each and prints a Markdown table of counts (curves, EEE triples considered
and kept, hidden length removed) and medians (step times, wall clock, peak memory).

Options:
  --runs N       runs per scene (default 3)
  --dmesh PATH   the dmesh binary (default: build/dmesh in the repository root)
  -h, --help     this text
EOF
}

me=bench_mesher.sh
# shellcheck source=tests/bench/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

runs=3
dmesh="$root/build/dmesh"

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
    *) echo "bench_mesher.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

bench_positive --runs "$runs"
bench_tools "$dmesh"
command -v python3 >/dev/null || { echo "bench_mesher.sh: python3 is required" >&2; exit 1; }

scenes=(
  scenes/cube-on-floor/cube-on-floor.obj
  scenes/cornell-box/cornell-box.obj
  scenes/table/table.obj
  scenes/boxes-100/boxes-100.obj
)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for scene in "${scenes[@]}"; do
  if [[ ! -f "$root/$scene" ]]; then
    echo "bench_mesher.sh: scene not found: $root/$scene" >&2
    exit 1
  fi
  name=$(basename "$scene" .obj)
  for ((i = 1; i <= runs; i++)); do
    dir="$tmp/$name/$i"
    mkdir -p "$dir"
    echo "bench: $name run $i/$runs" >&2
    bench_run "$dir" "dmesh mesh of $scene (run $i)" "$dmesh" mesh "$root/$scene" -o "$dir/OUT.obj" -q
    bench_wrote "$dir/OUT.json" "$scene"
  done
done

cpu=$(bench_cpu)

python3 - "$tmp" "$runs" "$(nproc)" "$cpu" "${scenes[@]}" <<'PY'
import json, os, statistics, sys

tmp, runs, nproc, cpu = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
scenes = sys.argv[5:]

steps = ["contacts", "events", "clipping", "triangulation", "refinement", "nodes"]
count_keys = [("counts", "polygons"), ("curves", "d0"), ("curves", "ev"),
              ("curves", "ev_occluder"), ("curves", "ve"), ("curves", "eee"),
              ("counts", "eee_triples_considered"), ("counts", "eee_triples_kept"),
              ("counts", "vertices"), ("counts", "triangles")]

def fail(msg):
    print("bench_mesher.sh: " + msg, file=sys.stderr)
    sys.exit(1)

rows, results = [], {}
for scene in scenes:
    name = os.path.splitext(os.path.basename(scene))[0]
    counts_seen = set()
    series = {k: [] for k in ["load"] + steps + ["total", "peak_kb"]}
    for i in range(1, runs + 1):
        d = os.path.join(tmp, name, str(i))
        try:
            with open(os.path.join(d, "OUT.json")) as f:
                j = json.load(f)
            sec = j["seconds"]
            series["load"].append(float(j["seconds_load"]))
            for s in steps:
                series[s].append(float(sec.get(s, 0.0)))  # clipping: newer binaries
            counts_seen.add(tuple(int(j[a][b]) for a, b in count_keys)
                            + (round(float(j["curves"]["hidden_length_removed"]), 3),
                               round(float(j["curves"]["ev_ve_length"]), 3)))
        except (OSError, ValueError, KeyError, TypeError) as e:
            fail("%s run %d: unreadable OUT.json: %r" % (name, i, e))
        with open(os.path.join(d, "wall")) as f:
            start, end = map(float, f.read().split())
        series["total"].append(end - start)
        with open(os.path.join(d, "maxrss")) as f:
            lines = [l for l in f.read().split() if l.strip()]
        try:
            series["peak_kb"].append(int(lines[-1]))
        except (IndexError, ValueError):
            fail("%s run %d: cannot read /usr/bin/time output %r" % (name, i, lines))
    if len(counts_seen) != 1:
        print("warning: %s: counts differ between runs: %s" % (name, sorted(counts_seen)),
              file=sys.stderr)
    counts = sorted(counts_seen)[0]
    med = {k: statistics.median(v) for k, v in series.items()}
    results[name] = (med, max(series["peak_kb"]))
    rows.append([name] + [str(c) for c in counts[:-2]]
                + ["%.4g of %.4g" % (counts[-2], counts[-1])]
                + ["%.3f" % med["load"]] + ["%.3f" % med[s] for s in steps]
                + ["%.2f" % med["total"], "%.1f" % (med["peak_kb"] / 1024.0)])

header = ["scene", "polygons", "curves d0", "ev", "of which occluder-occluder", "ve", "eee",
          "EEE triples considered", "EEE triples kept", "mesh vertices", "triangles",
          "hidden length removed",
          "load s", "contacts s", "events s", "clipping s", "triangulation s", "refinement s",
          "nodes s", "total s", "peak MB"]
print("| " + " | ".join(header) + " |")
print("|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|")
for r in rows:
    print("| " + " | ".join(r) + " |")
print()
print("Medians over %d run%s per scene; total s is the wall clock of the dmesh process "
      "(load to files written), peak MB its maximum resident set (/usr/bin/time %%M). "
      "Machine: nproc %s, CPU %s." % (runs, "" if runs == 1 else "s", nproc, cpu))
print()

def target(label, ok, detail):
    print("- %s: %s (%s)" % (label, "HOLDS" if ok else "MISSED", detail))

print("Targets:")
if "cornell-box" in results:
    t = results["cornell-box"][0]["total"]
    target("cornell-box under 5 s", t < 5.0, "median %.2f s" % t)
if "boxes-100" in results:
    t = results["boxes-100"][0]["total"]
    target("boxes-100 under 60 s", t < 60.0, "median %.2f s" % t)
worst = max(results.items(), key=lambda kv: kv[1][1])
peak_mb = worst[1][1] / 1024.0
target("peak under 2 GB", worst[1][1] < 2 * 1024 * 1024,
       "largest peak over all runs %.1f MB, %s" % (peak_mb, worst[0]))
PY
