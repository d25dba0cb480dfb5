#!/usr/bin/env bash
# Benchmark of `dmesh mesh` on 1 thread against more: the parallel speedup.
#
# Meshes each scene --runs times at every thread count of --threads (default "1 2"), the runs
# interleaved (run 1 at every count, then run 2, ...) so that a change in the machine's load
# falls on all counts alike, under /usr/bin/time (wall and CPU seconds, peak resident memory).
# Prints one Markdown row per scene and thread count with the medians and the speedup of the
# median wall time against the first thread count, then checks that the OBJ files of every
# thread count are byte-identical (the mesher's promise). The machine's load average is printed
# before and after: on a shared machine the speedup is only meaningful when it is low.
#
# Exit status: 0 when every run succeeded and the meshes are identical, 1 when dmesh failed or
# the meshes differ, 2 for a bad command line.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tests/bench/bench_threads.sh [--runs N] [--threads "1 2"] [--dmesh PATH]
                                    [--extra "ARGS"] [SCENE.obj...]

Meshes each scene (default: scenes/boxes-100 and scenes/cornell-box) N times at each thread
count, interleaved, and prints a Markdown table of the medians of wall and CPU seconds and peak
memory with the speedup against the first thread count; checks that the meshes of every thread
count are byte-identical.

Options:
  --runs N         runs per scene and thread count (default 3)
  --threads "A B"  thread counts, the first the reference (default "1 2")
  --dmesh PATH     the dmesh binary (default: build/dmesh in the repository root)
  --extra "ARGS"   further arguments for dmesh mesh (split at spaces), e.g. "--no-refine"
  -h, --help       this text
EOF
}

me=bench_threads.sh
# shellcheck source=tests/bench/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

runs=3
threads="1 2"
dmesh="$root/build/dmesh"
extra_text=""
scenes=()

while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) bench_need --runs $#; runs=$2; shift 2 ;;
    --runs=*) runs=${1#--runs=}; shift ;;
    --threads) bench_need --threads $#; threads=$2; shift 2 ;;
    --threads=*) threads=${1#--threads=}; shift ;;
    --dmesh) bench_need --dmesh $#; dmesh=$2; shift 2 ;;
    --dmesh=*) dmesh=${1#--dmesh=}; shift ;;
    --extra) bench_need --extra $#; extra_text=$2; shift 2 ;;
    --extra=*) extra_text=${1#--extra=}; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "$me: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
    *) scenes+=("$1"); shift ;;
  esac
done

bench_positive --runs "$runs"
read -r -a counts <<<"$threads" || true
[[ ${#counts[@]} -ge 1 ]] || { echo "$me: --threads needs at least one count" >&2; exit 2; }
for t in "${counts[@]}"; do bench_positive --threads "$t"; done
read -r -a extra <<<"$extra_text" || true
bench_tools "$dmesh"
command -v python3 >/dev/null || { echo "$me: python3 is required" >&2; exit 1; }
[[ ${#scenes[@]} -gt 0 ]] ||
  scenes=("$root/scenes/boxes-100/boxes-100.obj" "$root/scenes/cornell-box/cornell-box.obj")
for scene in "${scenes[@]}"; do
  [[ -f "$scene" ]] || { echo "$me: scene not found: $scene" >&2; exit 1; }
done

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load_before=$(cut -d' ' -f1-3 /proc/loadavg)

for si in "${!scenes[@]}"; do
  scene=${scenes[$si]}
  for ((i = 1; i <= runs; i++)); do
    for t in "${counts[@]}"; do
      # The same file name for every count (the OBJ names its MTL), one folder per count.
      dir="$tmp/$si/$t/$i"
      mkdir -p "$dir"
      echo "bench: $(basename "$scene") run $i/$runs, $t threads" >&2
      status=0
      /usr/bin/time -f '%e %U %S %M' -o "$dir/time" \
        "$dmesh" mesh "$scene" -o "$dir/mesh.obj" --threads "$t" -q "${extra[@]}" \
        >"$dir/stdout" 2>"$dir/stderr" || status=$?
      if [[ $status -ne 0 ]]; then
        echo "$me: dmesh mesh $scene --threads $t failed (exit $status):" >&2
        tail -n 20 "$dir/stderr" >&2 || true
        exit 1
      fi
    done
  done
done

python3 - "$tmp" "$runs" "$load_before" "$(cut -d' ' -f1-3 /proc/loadavg)" "$(bench_cpu)" \
  "$threads" "${scenes[@]}" <<'PY'
import filecmp, os, statistics, sys

tmp, runs, load_before, load_after, cpu, threads = sys.argv[1:7]
runs = int(runs)
counts = threads.split()
scenes = sys.argv[7:]
print("dmesh mesh, %d runs per row (medians), %s; load average before %s, after %s"
      % (runs, cpu, load_before, load_after))
print()
print("| scene | threads | wall s | CPU s | peak MB | speedup |")
print("| --- | ---: | ---: | ---: | ---: | ---: |")
same = True
for si, scene in enumerate(scenes):
    name = os.path.splitext(os.path.basename(scene))[0]
    ref = None
    for t in counts:
        walls, cpus, peaks = [], [], []
        for i in range(1, runs + 1):
            with open(os.path.join(tmp, str(si), t, str(i), "time")) as f:
                e, u, s, m = f.read().split()[-4:]
            walls.append(float(e))
            cpus.append(float(u) + float(s))
            peaks.append(int(m) / 1024.0)
        wall = statistics.median(walls)
        ref = wall if ref is None else ref
        print("| %s | %s | %.2f | %.2f | %.0f | %.2fx |"
              % (name, t, wall, statistics.median(cpus), max(peaks), ref / wall if wall else 0))
        first = os.path.join(tmp, str(si), counts[0], "1", "mesh.obj")
        for i in range(1, runs + 1):
            other = os.path.join(tmp, str(si), t, str(i), "mesh.obj")
            if not filecmp.cmp(first, other, shallow=False):
                print("bench_threads.sh: %s: the mesh of %s threads (run %d) differs from %s "
                      "thread(s)" % (name, t, i, counts[0]), file=sys.stderr)
                same = False
print()
print("meshes byte-identical for every thread count: %s" % ("yes" if same else "NO"))
sys.exit(0 if same else 1)
PY
