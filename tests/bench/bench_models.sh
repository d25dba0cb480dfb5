#!/usr/bin/env bash
# Benchmark of `dmesh mesh` on realistic models.
#
# The models (tessellated spheres and cylinders, two rotated cubes, a furnished room, a town of
# 1,000 boxes, a 100k-triangle terrain, and models of the assimp test collection when installed)
# are written by tests/bench/models/make_models.py into the models folder, unless its
# models.json already lists them. Each model is meshed --runs times with
#   dmesh mesh MODEL.obj -o OUT/MODEL/mesh.obj --time-limit S [--threads N] [EXTRA]
# under `timeout` (S plus a grace period, so that a run that does not stop at its own limit is
# reported as a hang) and /usr/bin/time (peak resident memory, wall and CPU seconds), smallest
# model first. One Markdown row per model: input faces, polygons and receivers, curves per type,
# triangles, the ratio of the triangles to the size bound 2 T_nocurves + 30 S (T_nocurves: the
# triangles of the same receivers refined to the same max edge without curves; S: the curve
# polyline segments before triangulation; from counts.triangles_no_curves and
# counts.curve_segments of the mesh JSON, `-` while dmesh does not report them), the medians of
# the seconds of every step of the JSON, the wall clock, peak memory, threads and CPU use.
# A model that stops at the time limit shows `limit`. The table also goes to
# OUT/bench_models.md and OUT/bench_models.json, and OUT/scaling.png plots seconds against input
# faces on log-log axes with the least-squares slope (matplotlib; skipped if missing).
#
# Exit status: 0 when every run finished (succeeded, or stopped at the time limit), 1 when dmesh
# failed otherwise (error, crash, hang) or a file is missing, 2 for a bad command line.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: tests/bench/bench_models.sh [--dmesh PATH] [--runs N] [--models a,b,c]
                                   [--time-limit S] [--threads N] [--extra "ARGS"]
                                   [--out DIR] [--models-dir DIR] [--assimp DIR]

Meshes the benchmark models with `dmesh mesh` and prints a Markdown table of input faces,
curves per type, triangles, size-bound ratio, seconds per step, wall seconds, peak memory and
threads (medians over the runs); writes bench_models.md, bench_models.json and scaling.png
(seconds against input faces, log-log, with the least-squares slope) into the output folder.

Options:
  --dmesh PATH       the dmesh binary (default: build/dmesh in the repository root)
  --runs N           runs per model, medians reported (default 3)
  --models a,b,c     models to run (default: every model of models.json), smallest first;
                     known: spheres two-cubes room town terrain spider wuson regr01 cylinder
  --time-limit S     seconds per run: passed to dmesh as --time-limit and enforced with
                     timeout after a grace period (default 600)
  --threads N        passed to dmesh as --threads N if `dmesh mesh --help` lists it
  --extra "ARGS"     further arguments for dmesh mesh (split at spaces), e.g. "--no-refine"
  --out DIR          output folder (default: build/bench-models-results in the repository)
  --models-dir DIR   folder of the models and models.json, written by
                     tests/bench/models/make_models.py when missing (default:
                     build/bench-models in the repository)
  --assimp DIR       folder of the assimp test models, for make_models.py
  -h, --help         this text
EOF
}

script_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$script_dir/../.." && pwd)
me=bench_models.sh

dmesh="$root/build/dmesh"
runs=3
models=""
time_limit=600
threads=""
extra_text=""
out="$root/build/bench-models-results"
models_dir="$root/build/bench-models"
assimp=""

need() { [[ $2 -ge 2 ]] || { echo "$me: $1 needs a value" >&2; usage >&2; exit 2; }; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --dmesh) need "$1" $#; dmesh=$2; shift 2 ;;
    --dmesh=*) dmesh=${1#*=}; shift ;;
    --runs) need "$1" $#; runs=$2; shift 2 ;;
    --runs=*) runs=${1#*=}; shift ;;
    --models) need "$1" $#; models=$2; shift 2 ;;
    --models=*) models=${1#*=}; shift ;;
    --time-limit) need "$1" $#; time_limit=$2; shift 2 ;;
    --time-limit=*) time_limit=${1#*=}; shift ;;
    --threads) need "$1" $#; threads=$2; shift 2 ;;
    --threads=*) threads=${1#*=}; shift ;;
    --extra) need "$1" $#; extra_text=$2; shift 2 ;;
    --extra=*) extra_text=${1#*=}; shift ;;
    --out) need "$1" $#; out=$2; shift 2 ;;
    --out=*) out=${1#*=}; shift ;;
    --models-dir) need "$1" $#; models_dir=$2; shift 2 ;;
    --models-dir=*) models_dir=${1#*=}; shift ;;
    --assimp) need "$1" $#; assimp=$2; shift 2 ;;
    --assimp=*) assimp=${1#*=}; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "$me: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

if ! [[ "$runs" =~ ^[1-9][0-9]*$ ]]; then
  echo "$me: --runs must be a positive integer, got '$runs'" >&2; exit 2
fi
if ! [[ "$time_limit" =~ ^[1-9][0-9]*$ ]]; then
  echo "$me: --time-limit must be a positive whole number of seconds, got '$time_limit'" >&2
  exit 2
fi
if [[ -n "$threads" && ! "$threads" =~ ^[0-9]+$ ]]; then
  echo "$me: --threads must be a non-negative integer, got '$threads'" >&2; exit 2
fi
if [[ -n "$models" && ! "$models" =~ ^[A-Za-z0-9_.-]+(,[A-Za-z0-9_.-]+)*$ ]]; then
  echo "$me: --models must be a comma-separated list of names, got '$models'" >&2; exit 2
fi
read -r -a extra <<<"$extra_text" || true

# A bare name is looked up on PATH; a path is made absolute (we run from other folders).
if [[ "$dmesh" != */* ]]; then
  dmesh=$(command -v "$dmesh" || echo "$dmesh")
fi
if [[ ! -x "$dmesh" || -d "$dmesh" ]]; then
  echo "$me: dmesh binary not found or not executable: $dmesh" >&2; exit 1
fi
dmesh=$(cd "$(dirname "$dmesh")" && pwd)/$(basename "$dmesh")
for tool in /usr/bin/time timeout python3; do
  if ! command -v "$tool" >/dev/null; then
    echo "$me: $tool is required (Debian packages time, coreutils, python3)" >&2; exit 1
  fi
done
mkdir -p "$out" "$models_dir"
out=$(cd "$out" && pwd)
models_dir=$(cd "$models_dir" && pwd)

# What this dmesh accepts.
help_text=$("$dmesh" mesh --help 2>&1 || true)
has_option() { grep -q -- "$1\\b" <<<"$help_text"; }
limit_args=()
if has_option --time-limit; then
  limit_args=(--time-limit "$time_limit")
else
  echo "$me: dmesh mesh does not list --time-limit; the limit is enforced by timeout only" >&2
fi
thread_args=()
thread_note=""
if [[ -n "$threads" ]]; then
  if has_option --threads; then
    thread_args=(--threads "$threads")
  else
    thread_note="dmesh mesh does not list --threads: --threads $threads not forwarded"
    echo "$me: $thread_note" >&2
  fi
fi
# timeout stops a run that outlives its own --time-limit by this much: dmesh checks its limit
# between polygons and every 256 refinement steps, so it may overrun a little.
grace=$((time_limit / 10 > 10 ? time_limit / 10 : 10))
hard_limit=$time_limit
[[ ${#limit_args[@]} -gt 0 ]] && hard_limit=$((time_limit + grace))

# The models: generate the requested ones that models.json does not list yet.
want=$models
if [[ -z "$want" ]]; then
  want=spheres,two-cubes,room,town,terrain,spider,wuson,regr01,cylinder
fi
missing=$(python3 - "$models_dir/models.json" "$want" <<'PY'
import json, os, sys
path, want = sys.argv[1], sys.argv[2].split(",")
have = set()
try:
    with open(path) as f:
        m = json.load(f)
    have = {e["name"] for e in m["models"]
            if os.path.isfile(os.path.join(os.path.dirname(path), e["obj"]))}
except (OSError, ValueError, KeyError, TypeError):
    pass
print(",".join(n for n in want if n not in have))
PY
)
if [[ -n "$missing" ]]; then
  echo "bench: writing models $missing into $models_dir" >&2
  gen=(python3 "$script_dir/models/make_models.py" "$models_dir" --models "$missing")
  [[ -n "$assimp" ]] && gen+=(--assimp "$assimp")
  "${gen[@]}" >&2
fi

# name<TAB>obj path<TAB>faces, smallest first; requested models that could not be made
# (assimp models without the collection) are skipped with a message.
plan=$(python3 - "$models_dir/models.json" "$want" "$models" <<'PY'
import json, os, sys
path, want, explicit = sys.argv[1], sys.argv[2].split(","), sys.argv[3]
with open(path) as f:
    m = json.load(f)
by = {e["name"]: e for e in m["models"]}
rows = []
for n in want:
    if n not in by:
        print("bench_models.sh: model %s not available, skipped" % n, file=sys.stderr)
        continue
    rows.append((int(by[n]["faces"]), n, os.path.join(os.path.dirname(path), by[n]["obj"])))
for faces, n, obj in sorted(rows):
    print("%s\t%s\t%d" % (n, obj, faces))
PY
)
if [[ -z "$plan" ]]; then
  echo "$me: no model to run" >&2; exit 1
fi

failed=0
while IFS=$'\t' read -r name obj faces; do
  dir="$out/$name"
  rm -rf "$dir"
  mkdir -p "$dir"
  for ((i = 1; i <= runs; i++)); do
    echo "bench: $name ($faces faces) run $i/$runs" >&2
    status=0
    /usr/bin/time -f '%M %e %U %S' -o "$dir/time.$i" \
      timeout -k 10 "$hard_limit" \
      "$dmesh" mesh "$obj" -o "$dir/mesh.obj" "${limit_args[@]}" "${thread_args[@]}" \
      "${extra[@]}" >"$dir/stdout.$i" 2>"$dir/stderr.$i" || status=$?
    echo "$status" >"$dir/status.$i"
    if [[ $status -eq 0 ]]; then
      if [[ ! -s "$dir/mesh.json" ]]; then
        echo "$me: dmesh wrote no $dir/mesh.json for $name" >&2
        echo 1000 >"$dir/status.$i"
        failed=1
        break
      fi
      cp "$dir/mesh.json" "$dir/run-$i.json"
    else
      if [[ $status -eq 4 ]] && grep -q 'time limit' "$dir/stderr.$i"; then
        echo "bench: $name stopped at the time limit of $time_limit s;" \
          "$(sed -n 's/.*\(seconds by stage: .*\)/\1/p' "$dir/stderr.$i" | tail -n 1)" >&2
      elif [[ $status -eq 124 || $status -eq 137 ]]; then
        if [[ ${#limit_args[@]} -eq 0 ]]; then
          echo "bench: $name stopped by timeout at $time_limit s" >&2
        else
          echo "$me: $name hangs: still running $grace s after its --time-limit of" \
            "$time_limit s, killed by timeout" >&2
          failed=1
        fi
      else
        echo "$me: dmesh failed on $name (run $i, exit $status):" >&2
        tail -n 5 "$dir/stderr.$i" | tr '\r' '\n' | grep -v '^ *$' >&2 || true
        failed=1
      fi
      break  # the other runs would end the same way
    fi
  done
  # The size bound's T_nocurves: the same receivers meshed with no curves, once, folded into
  # each run's JSON as counts.triangles_no_curves.
  if [[ -s "$dir/run-1.json" ]] && has_option --no-curves; then
    mkdir -p "$dir/nocurves"
    if timeout -k 10 "$hard_limit" "$dmesh" mesh "$obj" -o "$dir/nocurves/mesh.obj" --no-curves \
        --no-check -q "${thread_args[@]}" >/dev/null 2>"$dir/nocurves/stderr"; then
      python3 - "$dir" <<'PY'
import glob, json, os, sys
d = sys.argv[1]
with open(os.path.join(d, "nocurves", "mesh.json")) as f:
    t = json.load(f)["counts"]["triangles"]
for path in glob.glob(os.path.join(d, "run-*.json")):
    with open(path) as f:
        j = json.load(f)
    j.setdefault("counts", {})["triangles_no_curves"] = t
    with open(path, "w") as f:
        json.dump(j, f, indent=2)
PY
    fi
  fi
done <<<"$plan"

cpu=$(grep -m1 '^model name' /proc/cpuinfo 2>/dev/null | sed 's/^[^:]*:[[:space:]]*//' || true)
[[ -n "$cpu" ]] || cpu=$(uname -m)
version=$("$dmesh" --version 2>/dev/null | head -n 1 || true)

python3 - "$out" "$runs" "$time_limit" "$hard_limit" "${#limit_args[@]}" \
  "${thread_args[*]:-}" "$extra_text" "$(nproc)" "$cpu" "$dmesh" "$version" "$thread_note" \
  "$plan" <<'PY'
import json, math, os, re, statistics, sys

(out, runs, limit, hard, has_limit, thread_args, extra, nproc, cpu, dmesh,
 version, thread_note) = sys.argv[1:13]
plan = [l.split("\t") for l in sys.argv[13].splitlines() if l.strip()]
runs, limit, hard, has_limit = int(runs), int(limit), int(hard), int(has_limit) > 0


def num(x):
    return x if isinstance(x, (int, float)) and not isinstance(x, bool) else None


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def read(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


step_keys = []  # every key of "seconds" in first-seen order
results = []
for name, obj, faces in plan:
    d = os.path.join(out, name)
    r = {"name": name, "faces": int(faces), "obj": obj, "runs": [], "status": "ok",
         "detail": ""}
    for i in range(1, runs + 1):
        st = read(os.path.join(d, "status.%d" % i)).strip()
        if not st:
            break
        status = int(st)
        tm = read(os.path.join(d, "time.%d" % i)).split()
        run = {"exit": status}
        try:  # the last four numbers: /usr/bin/time's %M %e %U %S
            m_kb, wall, user, sys_ = (float(x) for x in tm[-4:])
            run.update(peak_mb=m_kb / 1024.0, wall=wall, cpu=user + sys_)
        except (ValueError, IndexError):
            run.update(peak_mb=None, wall=None, cpu=None)
        err = read(os.path.join(d, "stderr.%d" % i)).replace("\r", "\n")
        errlines = [l.strip() for l in err.splitlines() if l.strip()]
        run["warnings"] = [l for l in errlines if ": warning: " in l]
        if status == 0:
            try:
                with open(os.path.join(d, "run-%d.json" % i)) as f:
                    run["json"] = json.load(f)
            except (OSError, ValueError) as e:
                run["exit"] = status = 1000
                r["status"], r["detail"] = "error", "unreadable mesh JSON: %r" % e
        else:
            msg = [l for l in errlines if l.startswith("dmesh:")]
            msg = msg[-1] if msg else (errlines[-1] if errlines else "")
            run["message"] = msg
            stage = re.search(r"reached during (\S+)", msg)
            if status == 4 and "time limit" in msg:
                r["status"] = "limit"
                r["detail"] = "time limit %d s reached%s" % (
                    limit, " during " + stage.group(1) if stage else "")
            elif status in (124, 137):
                if has_limit:
                    r["status"] = "hang"
                    r["detail"] = ("still running %d s after its --time-limit of %d s, killed "
                                   "by timeout" % (hard - limit, limit))
                else:
                    r["status"] = "limit"
                    r["detail"] = "killed by timeout at %d s" % limit
            elif status == 4:
                r["status"], r["detail"] = "bound", msg
            elif status == 70:
                r["status"], r["detail"] = "internal error", msg
            elif status > 128:
                r["status"] = "signal %d" % (status - 128)
                r["detail"] = msg
            elif status != 1000:
                r["status"], r["detail"] = "exit %d" % status, msg
        r["runs"].append(run)
        if status != 0:
            break
    ok = [x for x in r["runs"] if x["exit"] == 0]
    if not r["runs"]:
        r["status"], r["detail"] = "not run", ""
    r["completed_runs"] = len(ok)
    r["peak_mb"] = median([x["peak_mb"] for x in r["runs"]])
    r["wall"] = median([x["wall"] for x in ok])
    r["cpu"] = median([x["cpu"] / x["wall"] if x["cpu"] is not None and x["wall"] else None
                       for x in r["runs"]])
    r["warnings"] = sorted({w for x in r["runs"] for w in x["warnings"]})
    if ok and r["status"] == "ok":
        j0 = ok[0]["json"]
        for x in ok:
            for k in x["json"].get("seconds", {}):
                if k not in step_keys and k != "load":  # the "load s" column already
                    step_keys.append(k)
        r["seconds"] = {k: median([num(x["json"].get("seconds", {}).get(k)) for x in ok])
                        for k in step_keys}
        r["seconds_load"] = median([num(x["json"].get("seconds_load")) for x in ok])
        counts, curves = j0.get("counts", {}), j0.get("curves", {})
        r["counts"], r["curves"] = counts, curves
        sig = {json.dumps([x["json"].get("counts"), x["json"].get("curves")], sort_keys=True)
               for x in ok}
        if len(sig) > 1:
            print("warning: %s: counts differ between runs" % name, file=sys.stderr)
        t_nc, segs = num(counts.get("triangles_no_curves")), num(counts.get("curve_segments"))
        tri = num(counts.get("triangles"))
        r["bound"] = 2 * t_nc + 30 * segs if t_nc is not None and segs is not None else None
        r["bound_ratio"] = tri / r["bound"] if r["bound"] and tri is not None else None
        th = counts.get("threads", j0.get("threads"))
        r["threads"] = th if th is not None else (thread_args.split()[-1] if thread_args
                                                  else None)
    else:
        r["threads"] = thread_args.split()[-1] if thread_args else None
    results.append(r)


def f(x, digits=3):
    if x is None:
        return "-"
    if isinstance(x, int):
        return "{:,}".format(x)
    return "%.*f" % (digits, x)


def cnt(r, group, key):
    v = r.get(group, {}).get(key)
    return "{:,}".format(v) if isinstance(v, int) else "-"


header = (["model", "input faces", "polygons", "receivers", "d0", "ev", "ve", "eee",
           "triangles", "T_nocurves", "S", "triangles / bound", "load s"]
          + ["%s s" % k for k in step_keys] + ["total s", "peak MB", "threads", "cpu"])
rows = []
for r in results:
    done = r["status"] == "ok"
    status_cell = f(r["wall"], 2) if done else r["status"]
    row = [r["name"], "{:,}".format(r["faces"])]
    if done:
        row += [cnt(r, "counts", "polygons"), cnt(r, "counts", "receivers"),
                cnt(r, "curves", "d0"), cnt(r, "curves", "ev"), cnt(r, "curves", "ve"),
                cnt(r, "curves", "eee"), cnt(r, "counts", "triangles"),
                cnt(r, "counts", "triangles_no_curves"), cnt(r, "counts", "curve_segments"),
                f(r["bound_ratio"], 3), f(r["seconds_load"], 3)]
        row += [f(r["seconds"].get(k), 3) for k in step_keys]
    else:
        row += ["-"] * (11 + len(step_keys))
    row += [status_cell, f(r["peak_mb"], 1), str(r["threads"]) if r["threads"] else "-",
            f(r["cpu"], 2)]
    rows.append(row)

# least-squares slope of log(seconds) against log(input faces), completed models only
pts = [(r["faces"], r["wall"]) for r in results
       if r["status"] == "ok" and r["wall"] and r["wall"] > 0]
slope = intercept = None
if len({p[0] for p in pts}) >= 2:
    xs = [math.log10(p[0]) for p in pts]
    ys = [math.log10(p[1]) for p in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    intercept = my - slope * mx

lines = ["| " + " | ".join(header) + " |",
         "|" + "|".join([":---"] + ["---:"] * (len(header) - 1)) + "|"]
lines += ["| " + " | ".join(row) + " |" for row in rows]
lines.append("")
foot = ("Medians over %d run%s per model (a model that fails or stops is not run again); "
        "total s is the wall clock of the dmesh process, peak MB its maximum resident set "
        "(/usr/bin/time %%M), cpu its CPU seconds over wall seconds; step seconds are the "
        "mesh JSON's `seconds` and `seconds_load`. triangles / bound: triangles over "
        "2 T_nocurves + 30 S (counts.triangles_no_curves, counts.curve_segments; `-` when "
        "dmesh does not report them). Time limit %d s per run (dmesh --time-limit%s); `limit`: "
        "stopped at the limit." % (runs, "" if runs == 1 else "s", limit,
                                   ", and timeout at %d s" % hard if has_limit else
                                   " not supported: timeout"))
if slope is not None:
    foot += (" Log-log least-squares slope of total seconds against input faces over the %d "
             "completed models: **%.2f**." % (len(pts), slope))
else:
    foot += " Log-log slope: - (fewer than two completed models)."
if thread_note:
    foot += " Threads: " + thread_note + "."
foot += " dmesh: %s%s%s. Machine: nproc %s, CPU %s." % (
    os.path.basename(dmesh), " (%s)" % version if version else "",
    ", extra arguments `%s`" % extra if extra else "", nproc, cpu)
lines.append(foot)
notes = [r for r in results if r["detail"] or r["warnings"]]
if notes:
    lines.append("")
    for r in notes:
        if r["detail"]:
            lines.append("- %s: %s: %s" % (r["name"], r["status"], r["detail"]))
        if r["warnings"]:
            lines.append("- %s: %d distinct warning%s, first: `%s`" % (
                r["name"], len(r["warnings"]), "" if len(r["warnings"]) == 1 else "s",
                os.path.basename(r["warnings"][0])))
text = "\n".join(lines) + "\n"
print(text, end="")
with open(os.path.join(out, "bench_models.md"), "w") as fh:
    fh.write(text)
for r in results:
    for x in r["runs"]:
        x.pop("json", None)
summary = {"dmesh": os.path.basename(dmesh), "version": version, "runs": runs,
           "time_limit": limit, "timeout": hard, "threads": thread_args.split()[-1]
           if thread_args else None, "extra": extra, "nproc": int(nproc), "cpu": cpu,
           "step_keys": step_keys, "slope": slope, "intercept": intercept,
           "models": results}
with open(os.path.join(out, "bench_models.json"), "w") as fh:
    json.dump(summary, fh, indent=2)
    fh.write("\n")
PY

# The plot, with whichever python3 has matplotlib (Debian's python3-matplotlib).
plotter=""
for py in python3 /usr/bin/python3; do
  if command -v "$py" >/dev/null && "$py" -c 'import matplotlib' 2>/dev/null; then
    plotter=$py; break
  fi
done
if [[ -z "$plotter" ]]; then
  echo "bench: matplotlib not found (Debian package python3-matplotlib): no scaling.png" >&2
else
  "$plotter" - "$out" <<'PY'
import json, math, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
with open(os.path.join(out, "bench_models.json")) as f:
    s = json.load(f)
fig, ax = plt.subplots(figsize=(7, 5))
done = [m for m in s["models"] if m["status"] == "ok" and m["wall"]]
stopped = [m for m in s["models"] if m["status"] != "ok" and m["runs"]]
if done:
    ax.loglog([m["faces"] for m in done], [m["wall"] for m in done], "o", color="C0",
              label="completed (median wall s)")
    for m in done:
        ax.annotate(m["name"], (m["faces"], m["wall"]), textcoords="offset points",
                    xytext=(4, 4), fontsize=8)
if stopped:
    ax.loglog([m["faces"] for m in stopped], [s["time_limit"]] * len(stopped), "^",
              color="C3", markerfacecolor="none", label="stopped at %d s (%s)" % (
                  s["time_limit"], ", ".join(sorted({m["status"] for m in stopped}))))
    for m in stopped:
        ax.annotate("%s (%s)" % (m["name"], m["status"]), (m["faces"], s["time_limit"]),
                    textcoords="offset points", xytext=(0, -10), fontsize=7, color="C3",
                    rotation=90, ha="center", va="top")
if s["slope"] is not None:
    xs = [m["faces"] for m in done]
    lo, hi = min(xs), max(xs)
    fit = lambda x: 10 ** (s["intercept"] + s["slope"] * math.log10(x))
    ax.loglog([lo, hi], [fit(lo), fit(hi)], "-", color="C0", alpha=0.5,
              label="least squares: slope %.2f" % s["slope"])
    ax.text(0.03, 0.95, "log-log slope %.2f" % s["slope"], transform=ax.transAxes,
            fontsize=11, va="top")
else:
    ax.text(0.03, 0.95, "log-log slope: - (fewer than two completed models)",
            transform=ax.transAxes, fontsize=10, va="top")
ys = [m["wall"] for m in done] + ([s["time_limit"]] if stopped else [])
if ys:
    ax.set_ylim(min(ys) / 30, max(ys) * 3)
xs = [m["faces"] for m in done + stopped]
if xs:
    ax.set_xlim(min(xs) / 2, max(xs) * 2)
ax.set_xlabel("input faces")
ax.set_ylabel("dmesh mesh wall seconds")
title = "dmesh mesh: seconds against input faces"
if s.get("extra"):
    title += " (%s)" % s["extra"]
ax.set_title(title)
ax.grid(True, which="both", alpha=0.3)
ax.legend(loc="lower right", fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(out, "scaling.png"), dpi=120)
PY
  echo "bench: wrote $out/bench_models.md, bench_models.json, scaling.png" >&2
fi
exit $failed
