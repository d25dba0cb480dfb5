#!/usr/bin/env bash
# Benchmark of `dmesh run` and `dmesh view` on the shipped scenes.
#
# Runs `dmesh run` on cornell-box N times with the default bounces and N times
# with --bounces 0 (mesh, solve and the four images in one process) and reads
# report.json (seconds_total, mesh.seconds, solve.seconds, view.seconds and
# view.modes.*.seconds). Then renders the solved cornell-box of the first
# default run N times each with `dmesh view --mode shaded` and `--mode
# reference` at 512x512, 4 spp; and, unless --scenes leaves it out, meshes and
# solves boxes-100 once each (`dmesh mesh`, `dmesh solve`, not in the tables)
# and renders it the same way. The render seconds and rays/s of `dmesh view`
# are parsed from its stderr line (it is run without -q), e.g.
#   view   shaded    PATH: 0.10 s, 1048576 rays (1.02e+07 rays/s)
# Prints two Markdown tables of medians over the runs, with the wall clock and
# the peak resident memory of each process (/usr/bin/time -f %M), then whether
# the targets hold: cornell-box `dmesh run` end to end under 15 s, with
# --bounces 0 under 2 s, a further shaded view of the solved cornell-box at
# 512x512, 4 spp under 1 s (wall clock of the `dmesh view` process, which
# includes reading the mesh and building the Embree scene).
#
# Exit status: 0 when every run succeeded (whether or not the targets hold),
# 1 when dmesh failed or produced an unreadable JSON or stderr line, 2 for a bad
# command line.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tests/bench/bench_viewer.sh [--runs N] [--scenes "S ..."] [--dmesh PATH]

Runs `dmesh run` on scenes/cornell-box N times (default bounces and --bounces 0),
then renders the solved cornell-box (and boxes-100, meshed and solved once) N times
each with `dmesh view` in shaded and reference mode at 512x512, 4 spp, and prints
Markdown tables of medians (stage and render times, rays/s, wall clock, peak memory).

Options:
  --runs N          runs per measurement (default 3)
  --scenes "S ..."  the scenes to view, out of cornell-box and boxes-100
                    (default "cornell-box boxes-100"; cornell-box is required,
                    since its `dmesh run` folder is what gets viewed)
  --dmesh PATH      the dmesh binary (default: build/dmesh in the repository root)
  -h, --help        this text
EOF
}

me=bench_viewer.sh
# shellcheck source=tests/bench/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

runs=3
dmesh="$root/build/dmesh"
scene_list="cornell-box boxes-100"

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
    --dmesh)
      bench_need --dmesh $#
      dmesh=$2; shift 2 ;;
    --dmesh=*) dmesh=${1#--dmesh=}; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "bench_viewer.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

bench_positive --runs "$runs"

read -r -a names <<<"$scene_list"
if [[ ${#names[@]} -eq 0 ]]; then
  echo "bench_viewer.sh: --scenes names no scene" >&2
  exit 2
fi
declare -A seen=()
for name in "${names[@]}"; do
  case "$name" in
    cornell-box|boxes-100) ;;
    *) echo "bench_viewer.sh: unknown scene '$name' (choose from: cornell-box boxes-100)" >&2
       exit 2 ;;
  esac
  if [[ -n "${seen[$name]+x}" ]]; then
    echo "bench_viewer.sh: scene '$name' given twice" >&2
    exit 2
  fi
  seen[$name]=1
done
if [[ -z "${seen[cornell-box]+x}" ]]; then
  echo "bench_viewer.sh: --scenes must include cornell-box" >&2
  exit 2
fi

bench_tools "$dmesh"
command -v python3 >/dev/null || { echo "bench_viewer.sh: python3 is required" >&2; exit 1; }

for name in "${names[@]}"; do
  if [[ ! -f "$root/scenes/$name/$name.obj" ]]; then
    echo "bench_viewer.sh: scene not found: $root/scenes/$name/$name.obj" >&2
    exit 1
  fi
done

size=512x512
spp=4
modes=(shaded reference)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

bench_start=$(date +%s.%N)
binary_before=$(cksum <"$dmesh")

# timed DIR CMD...: runs CMD with stdout/stderr/maxrss/wall in DIR; returns its status.
timed() {
  local dir=$1; shift
  local start end status=0
  mkdir -p "$dir"
  start=$(date +%s.%N)
  /usr/bin/time -f %M -o "$dir/maxrss" "$@" >"$dir/stdout" 2>"$dir/stderr" || status=$?
  end=$(date +%s.%N)
  printf '%s %s\n' "$start" "$end" >"$dir/wall"
  return $status
}

fail_run() {
  local what=$1 dir=$2 status=$3
  echo "bench_viewer.sh: $what failed (exit $status):" >&2
  tail -n 20 "$dir/stderr" >&2 || true
  tail -n 2 "$dir/maxrss" >&2 2>/dev/null || true
  exit 1
}

# 1. `dmesh run` on cornell-box, default bounces and --bounces 0.
cornell="$root/scenes/cornell-box/cornell-box.obj"
for variant in default b0; do
  opts=()
  label="default bounces"
  [[ $variant == default ]] || { opts=(--bounces 0); label="--bounces 0"; }
  for ((i = 1; i <= runs; i++)); do
    dir="$tmp/run-$variant/$i"
    echo "bench: cornell-box run ($label) $i/$runs" >&2
    status=0
    timed "$dir" "$dmesh" run "$cornell" -o "$dir/out" -q "${opts[@]}" || status=$?
    [[ $status -eq 0 ]] || fail_run "dmesh run on cornell-box ($label, run $i)" "$dir" $status
    if [[ ! -s "$dir/out/report.json" ]]; then
      echo "bench_viewer.sh: dmesh run wrote no $dir/out/report.json" >&2
      exit 1
    fi
  done
done

# 2. Solutions to view: cornell-box from the first default run, boxes-100 made here.
declare -A solved=([cornell-box]="$tmp/run-default/1/out/solved.ply")
if [[ -n "${seen[boxes-100]+x}" ]]; then
  d="$tmp/boxes-100"
  mkdir -p "$d"
  echo "bench: boxes-100 mesh (once)" >&2
  status=0
  timed "$d/mesh" "$dmesh" mesh "$root/scenes/boxes-100/boxes-100.obj" -o "$d/mesh.obj" -q \
    || status=$?
  [[ $status -eq 0 && -s "$d/mesh.obj" ]] || fail_run "dmesh mesh on boxes-100" "$d/mesh" $status
  echo "bench: boxes-100 solve (once)" >&2
  status=0
  timed "$d/solve" "$dmesh" solve "$d/mesh.obj" -o "$d/solved.ply" -q || status=$?
  [[ $status -eq 0 && -s "$d/solved.ply" ]] || fail_run "dmesh solve on boxes-100" "$d/solve" $status
  solved[boxes-100]="$d/solved.ply"
fi

for name in "${names[@]}"; do
  for mode in "${modes[@]}"; do
    for ((i = 1; i <= runs; i++)); do
      dir="$tmp/view-$name-$mode/$i"
      echo "bench: $name view $mode $i/$runs" >&2
      status=0
      timed "$dir" "$dmesh" view "${solved[$name]}" -o "$dir/X.png" \
        --size "$size" --spp "$spp" --mode "$mode" || status=$?
      [[ $status -eq 0 ]] || fail_run "dmesh view on $name ($mode, run $i)" "$dir" $status
      if [[ ! -s "$dir/X.png" ]]; then
        echo "bench_viewer.sh: dmesh view wrote no $dir/X.png for $name ($mode)" >&2
        exit 1
      fi
    done
  done
done

bench_end=$(date +%s.%N)
if [[ "$(cksum <"$dmesh")" != "$binary_before" ]]; then
  echo "warning: $dmesh changed while the benchmark ran; the figures may mix two builds" >&2
fi

cpu=$(bench_cpu)

python3 - "$tmp" "$runs" "$(nproc)" "$cpu" "$size" "$spp" "$bench_start" "$bench_end" \
  "${names[@]}" <<'PY'
import json, os, re, statistics, sys

tmp, runs, nproc, cpu, size, spp = (sys.argv[1], int(sys.argv[2]), sys.argv[3],
                                    sys.argv[4], sys.argv[5], sys.argv[6])
bench_seconds = float(sys.argv[8]) - float(sys.argv[7])
names = sys.argv[9:]
modes = ["shaded", "reference"]

def fail(msg):
    print("bench_viewer.sh: " + msg, file=sys.stderr)
    sys.exit(1)

def wall(d):
    with open(os.path.join(d, "wall")) as f:
        start, end = map(float, f.read().split())
    return end - start

def peak_kb(d, what):
    with open(os.path.join(d, "maxrss")) as f:
        lines = [l for l in f.read().split() if l.strip()]
    try:
        return int(lines[-1])
    except (IndexError, ValueError):
        fail("%s: cannot read /usr/bin/time output %r" % (what, lines))

def table(header, rows):
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join(["---"] * 2 + ["---:"] * (len(header) - 2)) + "|")
    for r in rows:
        print("| " + " | ".join(r) + " |")

# (a) dmesh run
run_rows, run_med = [], {}
for variant in ["default", "b0"]:
    keys = ["wall", "total", "mesh", "solve", "view", "shaded", "reference", "peak_kb"]
    s = {k: [] for k in keys}
    bounces_seen = set()
    for i in range(1, runs + 1):
        d = os.path.join(tmp, "run-" + variant, str(i))
        what = "cornell-box run (%s) %d" % ("default bounces" if variant == "default" else "--bounces 0", i)
        try:
            with open(os.path.join(d, "out", "report.json")) as f:
                j = json.load(f)
            s["total"].append(float(j["seconds_total"]))
            s["mesh"].append(float(j["mesh"]["seconds"]))
            s["solve"].append(float(j["solve"]["seconds"]))
            s["view"].append(float(j["view"]["seconds"]))
            m = j["view"]["modes"]
            for mode in ["shaded", "wire", "reference", "error"]:
                for k in ["seconds", "primary_rays", "rays_per_second", "backprojections"]:
                    float(m[mode][k])
            s["shaded"].append(float(m["shaded"]["seconds"]))
            s["reference"].append(float(m["reference"]["seconds"]))
            bounces_seen.add(int(j["solve"]["bounces"]))
        except (OSError, ValueError, KeyError, TypeError) as e:
            fail("%s: unreadable report.json: %r" % (what, e))
        s["wall"].append(wall(d))
        s["peak_kb"].append(peak_kb(d, what))
    med = {k: statistics.median(v) for k, v in s.items()}
    run_med[variant] = med
    b = "/".join(str(x) for x in sorted(bounces_seen))
    if variant == "default":
        b += " (default)"
    run_rows.append(["cornell-box", b, "%.2f" % med["wall"], "%.3f" % med["mesh"],
                     "%.3f" % med["solve"], "%.3f" % med["view"], "%.3f" % med["shaded"],
                     "%.3f" % med["reference"], "%.1f" % (med["peak_kb"] / 1024.0)])

# (b) dmesh view
line_re = re.compile(r"^view\s+(\w+)\s+.*: ([0-9.]+) s, ([0-9]+) rays "
                     r"\(([-+0-9.eE]+) rays/s\)")
view_rows, view_med = [], {}
for name in names:
    for mode in modes:
        s = {k: [] for k in ["wall", "render", "rps", "peak_kb"]}
        for i in range(1, runs + 1):
            d = os.path.join(tmp, "view-%s-%s" % (name, mode), str(i))
            what = "%s view %s %d" % (name, mode, i)
            with open(os.path.join(d, "stderr")) as f:
                hits = [line_re.match(l) for l in f]
            hits = [h for h in hits if h and h.group(1) == mode]
            if len(hits) != 1:
                fail("%s: expected one 'view %s ...: S s, N rays (R rays/s)' line on stderr, "
                     "found %d" % (what, mode, len(hits)))
            secs, rays, rps = float(hits[0].group(2)), int(hits[0].group(3)), float(hits[0].group(4))
            # The printed seconds have two decimals, the rate three significant
            # digits: rays / rate is the finer figure.
            s["render"].append(rays / rps if rps > 0 else secs)
            s["rps"].append(rps)
            s["wall"].append(wall(d))
            s["peak_kb"].append(peak_kb(d, what))
        med = {k: statistics.median(v) for k, v in s.items()}
        view_med[(name, mode)] = med
        view_rows.append([name, mode, size, spp, "%.2f" % med["wall"], "%.3f" % med["render"],
                          "%.2f M" % (med["rps"] / 1e6), "%.1f" % (med["peak_kb"] / 1024.0)])

plural = "" if runs == 1 else "s"
print("Runs: %d per measurement; nproc %s; CPU %s." % (runs, nproc, cpu))
print()
print("`dmesh run` (mesh + solve + shaded, wire, reference, error images at the "
      "default 512x512, 4 spp):")
print()
table(["scene", "bounces", "total s (wall)", "mesh s", "solve s",
       "view s (all four images)", "shaded render s", "reference render s", "peak MB"],
      run_rows)
print()
print("Medians over %d run%s; total s is the wall clock of the dmesh run process, the "
      "other times come from its report.json (mesh.seconds, solve.seconds, view.seconds, "
      "view.modes.{shaded,reference}.seconds); peak MB is its maximum resident set "
      "(/usr/bin/time %%M)." % (runs, plural))
print()
print("`dmesh view` of a solved scene (cornell-box: the first default `dmesh run` folder; "
      "boxes-100: meshed and solved once beforehand):")
print()
table(["scene", "mode", "size", "spp", "wall s", "render s", "rays/s", "peak MB"], view_rows)
print()
print("Medians over %d run%s; wall s is the wall clock of the dmesh view process "
      "(reading the solution and mesh, building the Embree scene, rendering, writing the "
      "PNG); render s is primary rays / rays/s from its stderr line "
      "(`view MODE PATH: S s, N rays (R rays/s)`); peak MB its maximum resident set."
      % (runs, plural))
bx = os.path.join(tmp, "boxes-100")
if os.path.isdir(bx):
    print("boxes-100 setup (once, not in the medians): `dmesh mesh` %.2f s wall, "
          "`dmesh solve` %.2f s wall." % (wall(os.path.join(bx, "mesh")),
                                          wall(os.path.join(bx, "solve"))))
print()

def target(label, ok, detail):
    print("- %s: %s (%s)" % (label, "holds" if ok else "MISSED", detail))

print("Targets:")
t = run_med["default"]["wall"]
target("cornell-box `dmesh run` end to end < 15 s", t < 15.0, "median %.2f s" % t)
t = run_med["b0"]["wall"]
target("cornell-box `dmesh run --bounces 0` end to end < 2 s", t < 2.0, "median %.2f s" % t)
t = view_med[("cornell-box", "shaded")]["wall"]
target("further view of the solved cornell-box, 512x512, 4 spp, shaded < 1 s (wall)",
       t < 1.0, "median %.2f s" % t)
print()
print("Benchmark took %.0f s in all." % bench_seconds)
PY
