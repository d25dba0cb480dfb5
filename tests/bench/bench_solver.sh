#!/usr/bin/env bash
# Benchmark of `dmesh solve` on the shipped scenes.
#
# Meshes cornell-box and boxes-100 once each (`dmesh mesh`, not part of the
# table), then solves each mesh N times with --ray-benchmark (20,000,000 rays
# for cornell-box, 50,000,000 for boxes-100) and prints one Markdown table with
# the medians over the runs of the counts, the ray throughputs and the step
# times (from the output JSON's "counts", "rays", "seconds" objects and
# "raw_rays_per_second", "gather_to_raw_ratio", "iterations"), of the process's
# wall clock and of its peak resident memory (/usr/bin/time -f %M), then whether
# the targets hold: cornell-box exact direct light at 50,000 nodes/s or more,
# the whole cornell-box solve (seconds.total) under 10 s, and gathering shadow
# rays at least half as fast as Embree's raw occlusion rays.
#
# Exit status: 0 when every run succeeded (whether or not the targets hold),
# 1 when dmesh failed or produced an unreadable JSON, 2 for a bad command line.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tests/bench/bench_solver.sh [--runs N] [--scenes "S ..."] [--gather-rays N] [--dmesh PATH]

Meshes scenes/cornell-box and scenes/boxes-100 once each, solves each mesh N times
(with --ray-benchmark) and prints a Markdown table of medians (counts, ray
throughputs, step times, wall clock, peak memory).

Options:
  --runs N          solves per scene (default 3)
  --scenes "S ..."  the scenes, out of cornell-box and boxes-100
                    (default "cornell-box boxes-100")
  --gather-rays N   passed to `dmesh solve` (default: dmesh's own default)
  --dmesh PATH      the dmesh binary (default: build/dmesh in the repository root)
  -h, --help        this text
EOF
}

me=bench_solver.sh
# shellcheck source=tests/bench/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

runs=3
dmesh="$root/build/dmesh"
scene_list="cornell-box boxes-100"
gather_rays=""

while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs)
      bench_need --runs $#
      runs=$2; shift 2 ;;
    --runs=*) runs=${1#--runs=}; shift ;;
    --scenes)
      bench_need --scenes $#
      scene_list=$2; shift 2 ;;
    --scenes=*) scene_list=${1#--scenes=}; shift ;;
    --gather-rays)
      bench_need --gather-rays $#
      gather_rays=$2; shift 2 ;;
    --gather-rays=*) gather_rays=${1#--gather-rays=}; shift ;;
    --dmesh)
      bench_need --dmesh $#
      dmesh=$2; shift 2 ;;
    --dmesh=*) dmesh=${1#--dmesh=}; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "bench_solver.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

bench_positive --runs "$runs"
[[ -z "$gather_rays" ]] || bench_positive --gather-rays "$gather_rays"

# Rays for --ray-benchmark, per scene.
declare -A bench_rays=([cornell-box]=20000000 [boxes-100]=50000000)
read -r -a names <<<"$scene_list"
if [[ ${#names[@]} -eq 0 ]]; then
  echo "bench_solver.sh: --scenes names no scene" >&2
  exit 2
fi
declare -A seen=()
for name in "${names[@]}"; do
  if [[ -z "${bench_rays[$name]+x}" ]]; then
    echo "bench_solver.sh: unknown scene '$name' (choose from: cornell-box boxes-100)" >&2
    exit 2
  fi
  if [[ -n "${seen[$name]+x}" ]]; then
    echo "bench_solver.sh: scene '$name' given twice" >&2
    exit 2
  fi
  seen[$name]=1
done

bench_tools "$dmesh"
command -v python3 >/dev/null || { echo "bench_solver.sh: python3 is required" >&2; exit 1; }

solve_opts=()
[[ -z "$gather_rays" ]] || solve_opts+=(--gather-rays "$gather_rays")

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for name in "${names[@]}"; do
  scene="scenes/$name/$name.obj"
  if [[ ! -f "$root/$scene" ]]; then
    echo "bench_solver.sh: scene not found: $root/$scene" >&2
    exit 1
  fi
  dir="$tmp/$name"
  mkdir -p "$dir"
  echo "bench: $name mesh" >&2
  status=0
  "$dmesh" mesh "$root/$scene" -o "$dir/mesh.obj" -q \
    >"$dir/mesh.stdout" 2>"$dir/mesh.stderr" || status=$?
  if [[ $status -ne 0 || ! -s "$dir/mesh.obj" ]]; then
    echo "bench_solver.sh: dmesh mesh failed on $scene (exit $status):" >&2
    tail -n 20 "$dir/mesh.stderr" >&2 || true
    exit 1
  fi
  for ((i = 1; i <= runs; i++)); do
    run="$dir/run$i"
    mkdir -p "$run"
    echo "bench: $name solve run $i/$runs" >&2
    bench_run "$run" "dmesh solve of $name (run $i)" "$dmesh" solve "$dir/mesh.obj" \
      -o "$run/solved.ply" -q --ray-benchmark "${bench_rays[$name]}" "${solve_opts[@]}"
    bench_wrote "$run/solved.json" "$name"
  done
done

cpu=$(bench_cpu)

python3 - "$tmp" "$runs" "$(nproc)" "$cpu" "${names[@]}" <<'PY'
import json, os, statistics, sys

tmp, runs, nproc, cpu = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
names = sys.argv[5:]

def fail(msg):
    print("bench_solver.sh: " + msg, file=sys.stderr)
    sys.exit(1)

series_keys = ["gather", "gather_rps", "raw_rps", "ratio", "direct", "direct_nps",
               "form_factors", "iterations", "iterations_s", "total", "wall", "peak_kb"]

rows, results = [], {}
for name in names:
    counts_seen, direct_modes, unconverged = set(), set(), 0
    series = {k: [] for k in series_keys}
    for i in range(1, runs + 1):
        d = os.path.join(tmp, name, "run%d" % i)
        try:
            with open(os.path.join(d, "solved.json")) as f:
                j = json.load(f)
            c, r, sec = j["counts"], j["rays"], j["seconds"]
            nodes = int(c["nodes"])
            counts_seen.add((nodes, int(c["patches"]), int(c["pairs"])))
            series["gather"].append(int(r["gather"]))
            series["gather_rps"].append(float(r["gather_rays_per_second"]))
            series["raw_rps"].append(float(j["raw_rays_per_second"]))
            series["ratio"].append(float(j["gather_to_raw_ratio"]))
            direct = float(sec["direct"])
            series["direct"].append(direct)
            series["direct_nps"].append(nodes / direct if direct > 0 else float("inf"))
            series["form_factors"].append(float(sec["form_factors"]))
            series["iterations"].append(int(j["iterations"]))
            series["iterations_s"].append(float(sec["iterations"]))
            series["total"].append(float(sec["total"]))
            float(sec["setup"])
            float(j["seconds_read"])
            if not j["converged"]:
                unconverged += 1
            direct_modes.add(j.get("options", {}).get("direct", "?"))
        except (OSError, ValueError, KeyError, TypeError) as e:
            fail("%s run %d: unreadable solved.json: %r" % (name, i, e))
        with open(os.path.join(d, "wall")) as f:
            start, end = map(float, f.read().split())
        series["wall"].append(end - start)
        with open(os.path.join(d, "maxrss")) as f:
            lines = [l for l in f.read().split() if l.strip()]
        try:
            series["peak_kb"].append(int(lines[-1]))
        except (IndexError, ValueError):
            fail("%s run %d: cannot read /usr/bin/time output %r" % (name, i, lines))
    if len(counts_seen) != 1:
        print("warning: %s: counts differ between runs: %s" % (name, sorted(counts_seen)),
              file=sys.stderr)
    if unconverged:
        print("warning: %s: %d of %d runs did not converge" % (name, unconverged, runs),
              file=sys.stderr)
    counts = sorted(counts_seen)[0]
    med = {k: statistics.median(v) for k, v in series.items()}
    results[name] = (med, direct_modes)
    rows.append([name] + [str(x) for x in counts] + [
        "%d" % round(med["gather"]),
        "%.1f M" % (med["gather_rps"] / 1e6),
        "%.1f M" % (med["raw_rps"] / 1e6),
        "%.2f" % med["ratio"],
        "%.3f" % med["direct"],
        "%.0f" % med["direct_nps"],
        "%.3f" % med["form_factors"],
        "%g" % med["iterations"],
        "%.3f" % med["iterations_s"],
        "%.3f" % med["total"],
        "%.2f" % med["wall"],
        "%.1f" % (med["peak_kb"] / 1024.0),
    ])

header = ["scene", "nodes", "patches", "pairs", "gather rays", "gather rays/s",
          "raw Embree rays/s", "gather/raw", "direct s", "direct nodes/s",
          "form factors s", "iterations", "iterations s", "solve total s", "wall s",
          "peak MB"]
print("| " + " | ".join(header) + " |")
print("|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|")
for r in rows:
    print("| " + " | ".join(r) + " |")
print()
print("Medians over %d run%s per scene (mesh made once per scene, not timed here); "
      "solve total s is the solver's seconds.total (without reading the mesh or the ray "
      "benchmark), wall s the wall clock of the dmesh solve process including "
      "--ray-benchmark, peak MB its maximum resident set (/usr/bin/time %%M). "
      "Machine: nproc %s, CPU %s." % (runs, "" if runs == 1 else "s", nproc, cpu))
print()

def target(label, ok, detail):
    print("- %s: %s (%s)" % (label, "holds" if ok else "MISSED", detail))

print("Targets:")
if "cornell-box" in results:
    med, modes = results["cornell-box"]
    v = med["direct_nps"]
    note = "" if modes == {"exact"} else ", direct mode %s" % "/".join(sorted(modes))
    target("cornell-box exact direct >= 50,000 nodes/s", v >= 50000,
           "median %.0f nodes/s%s" % (v, note))
    t = med["total"]
    target("cornell-box whole solve (seconds.total) < 10 s", t < 10.0, "median %.3f s" % t)
for name in names:
    v = results[name][0]["ratio"]
    target("%s gather/raw >= 0.5" % name, v >= 0.5, "median %.2f" % v)
PY
