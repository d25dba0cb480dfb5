#!/usr/bin/env bash
# Benchmark of `dmesh compare` on the leak scenes: wall clock and the figures it reports.
#
# Runs dmesh compare N times per scene and light (direct only, with interreflection) and prints
# a Markdown table of medians: nodes, reference samples, seconds (wall, and compare.json's
# seconds_total), and the uniform / discontinuity ratios of L1, light leak and shadow leak.
# Exit status: 0 when every run succeeded, 1 when dmesh failed, 2 for a bad command line.
set -euo pipefail
runs=3
me=bench_compare.sh
# shellcheck source=tests/bench/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
dmesh="$root/build/dmesh"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) bench_need --runs $#; runs=$2; shift 2 ;;
    --dmesh) bench_need --dmesh $#; dmesh=$2; shift 2 ;;
    -h|--help) echo "Usage: tests/bench/bench_compare.sh [--runs N] [--dmesh PATH]"; exit 0 ;;
    *) echo "bench_compare.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
bench_positive --runs "$runs"
bench_tools "$dmesh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for scene in cube-on-floor wall-light-leak panel-shadow-leak cornell-box; do
  for bounces in 0 100; do
    for ((i = 1; i <= runs; i++)); do
      out="$tmp/$scene-b$bounces-$i"
      t0=$(date +%s.%N)
      "$dmesh" compare "$root/scenes/$scene/$scene.obj" -o "$out" --bounces "$bounces" -q \
        || { echo "bench_compare.sh: dmesh compare failed on $scene" >&2; exit 1; }
      t1=$(date +%s.%N)
      echo "$t0 $t1" >"$out/wall"
    done
  done
done
python3 - "$tmp" "$runs" <<'PY'
import json, os, statistics, sys
tmp, runs = sys.argv[1], int(sys.argv[2])
print("| scene | light | nodes | samples | wall s | compare s | L1 ratio | light leak ratio | shadow leak ratio |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
for scene in ("cube-on-floor", "wall-light-leak", "panel-shadow-leak", "cornell-box"):
    for b in (0, 100):
        wall, tot, rows = [], [], []
        for i in range(1, runs + 1):
            d = os.path.join(tmp, f"{scene}-b{b}-{i}")
            t0, t1 = map(float, open(os.path.join(d, "wall")).read().split())
            wall.append(t1 - t0)
            j = json.load(open(os.path.join(d, "compare.json")))
            tot.append(j["seconds_total"])
            rows.append(j)
        j = rows[0]
        u, dm = j["uniform"], j["discontinuity"]
        r = lambda k: (u[k] / dm[k]) if dm[k] > 0 else float("inf")
        print(f"| {scene} | {'interreflection' if b else 'direct'} | {dm['nodes']} | {j['samples']} | "
              f"{statistics.median(wall):.2f} | {statistics.median(tot):.2f} | {r('l1'):.3g} | "
              f"{r('light_leak'):.3g} | {r('shadow_leak'):.3g} |")
print(f"\nMedians over {runs} runs; machine: nproc {os.cpu_count()}.")
PY
