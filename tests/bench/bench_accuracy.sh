#!/usr/bin/env bash
# Accuracy of `dmesh run` against Mitsuba 3 over the whole image, before and after the
# accurate defaults (a posteriori refinement to --target-error, --edge-spp, the near-field
# gather).
#
#   tests/bench/bench_accuracy.sh VENV_PYTHON DMESH CACHE [SCENE ...]
#
# VENV_PYTHON is the Python of the Mitsuba environment (tests/mitsuba/setup_venv.sh), DMESH
# the binary, CACHE a folder for the Mitsuba references and the dmesh outputs. For each scene
# (default cornell-box cube-on-floor table) it renders, once, the Mitsuba references into
# CACHE (tests/mitsuba/whole_image.py reference: direct light at 512x512, 2 x 512 spp;
# interreflection at 256x256, 2 x 1024 spp; minutes each on 2 cores), then runs
#   before: --target-error 0 --edge-spp 0 --near-field 0 (the earlier defaults)
#   after:  the defaults
# with --bounces 0 at 512x512 and with interreflection at 256x256, and prints a Markdown
# table: nodes, seconds of the run (solve), relative RMS over the non-emitter pixels and the
# mean, 95th percentile and worst relative difference over the 8x8 blocks without emitter
# pixels (silhouettes, creases and contacts included), and the interior-block mean of the
# ctest cross-check. Seconds are CPU-loaded wall clock: read them as rough.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 VENV_PYTHON DMESH CACHE [SCENE ...]" >&2
  exit 2
fi
py=$1
dmesh=$(realpath "$2")
cache=$(realpath -m "$3")
shift 3
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(cornell-box cube-on-floor table)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
wi="$root/tests/mitsuba/whole_image.py"
mkdir -p "$cache"

echo "| scene | mode | settings | nodes | run s | solve s | rel. RMS | blocks mean | p95 | worst | interior mean |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for scene in "${scenes[@]}"; do
  for mode in direct interreflection; do
    if [ $mode = direct ]; then size=512x512; spp=256; extra=(--bounces 0)
    else size=256x256; spp=1024; extra=(); fi
    if [ ! -f "$cache/$scene-$mode-$size.exr" ]; then
      "$py" "$wi" "$py" reference "$scene" $mode "$cache" --size $size --spp $spp >&2
    fi
    for settings in before after; do
      out="$cache/$scene-$mode-$settings"
      flags=()
      [ $settings = before ] && flags=(--target-error 0 --edge-spp 0 --near-field 0)
      (cd "$root" && "$dmesh" run "scenes/$scene/$scene.obj" -q -o "$out" --size $size \
        "${extra[@]}" "${flags[@]}")
      fig=$("$py" "$wi" "$py" figures "$scene" $mode "$cache" "$out/shaded.exr" --size $size)
      read -r nodes run solve < <("$py" -c 'import json,sys; r=json.load(open(sys.argv[1]))
print(r["mesh"]["nodes"], "%.2f" % r["seconds_total"], "%.2f" % r["solve"]["seconds"])' \
        "$out/report.json")
      "$py" - "$scene" $mode $settings "$nodes" "$run" "$solve" "$fig" <<'PY'
import re, sys
scene, mode, settings, nodes, run, solve, fig = sys.argv[1:]
g = lambda k: re.search(k, fig).group(1)
interior = g(r'interior \(\d+\) mean ([0-9.]+%)')  # no backslash inside an f-string before 3.12
print(f"| {scene} | {mode} | {settings} | {int(nodes):,} | {run} | {solve} | {g(r'rel RMS ([0-9.]+%)')} "
      f"| {g(r'mean ([0-9.]+%) p95')} | {g(r'p95 ([0-9.]+%)')} | {g(r'worst ([0-9.]+%)')} "
      f"| {interior} |")
PY
    done
  done
done
