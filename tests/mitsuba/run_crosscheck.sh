#!/usr/bin/env bash
# The ctest test `mitsuba_crosscheck`: dmesh against Mitsuba 3 on cornell-box and
# cube-on-floor, direct light and interreflection, at 128x128.
#
#   bash tests/mitsuba/run_crosscheck.sh DMESH SOURCE_DIR BINARY_DIR
#
# Sets up (or reuses) the pinned virtual environment BINARY_DIR/mitsuba-venv
# (setup_venv.sh), runs compare.py for each scene into
# BINARY_DIR/mitsuba-crosscheck/SCENE (dmesh outputs, SCENE-crosscheck.json),
# prints a table of the figures and fails when the venv cannot be set up (pip
# could not install: CI must see the cross-check run, so this is a failure, not a
# skip), when dmesh fails, or when a comparison is over its threshold (mean
# relative block difference 1% direct, 3% interreflection).
set -euo pipefail

if [ $# -ne 3 ]; then
  echo "usage: $0 DMESH SOURCE_DIR BINARY_DIR" >&2
  exit 2
fi
dmesh=$1
source_dir=$2
binary_dir=$3
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
venv="$binary_dir/mitsuba-venv"
work="$binary_dir/mitsuba-crosscheck"
start=$SECONDS

if ! bash "$here/setup_venv.sh" "$venv"; then
  echo "mitsuba_crosscheck: FAILED to set up the Mitsuba environment in $venv" >&2
  exit 1
fi
echo "mitsuba_crosscheck: environment ready after $((SECONDS - start)) s"

status=0
jsons=()
for scene in cornell-box cube-on-floor; do
  if ! "$venv/bin/python" "$here/compare.py" "$venv/bin/python" "$dmesh" "$scene" \
      "$work/$scene" --source "$source_dir"; then
    status=1
  fi
  jsons+=("$work/$scene/$scene-crosscheck.json")
done

"$venv/bin/python" - "${jsons[@]}" <<'PY' || status=1
import json, os, sys
print()
print("| scene | mode | blocks kept | mean rel. diff | 95th pct | dmesh s | Mitsuba spp | Mitsuba s "
      "| Mitsuba noise | Mitsuba to dmesh's mean diff (independent) | (ldsampler) "
      "| whole image: rel. RMS | all blocks mean / p95 / worst | result |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for path in sys.argv[1:]:
    if not os.path.exists(path):
        print(f"| {os.path.basename(path)} missing |")
        continue
    with open(path) as f:
        doc = json.load(f)
    for r in doc["results"]:
        w = r["whole_image"]
        lad = []
        for s in ("independent", "ldsampler"):
            x = r["mitsuba_to_dmesh_accuracy"][s]["reached"]
            lad.append(f"{x['spp']} spp, {x['seconds']:.2f} s" if x else "not reached")
        print(f"| {r['scene']} | {r['mode']} | {r['blocks_kept']}/{r['blocks_total']} "
              f"| {100 * r['mean_rel_diff']:.2f}% | {100 * r['p95_rel_diff']:.2f}% "
              f"| {r['dmesh_seconds']:.2f} | {r['mitsuba_spp']} | {r['mitsuba_seconds']:.1f} "
              f"| {100 * r['mitsuba_noise']:.3f}% | {lad[0]} | {lad[1]} "
              f"| {100 * w['rel_rms']:.2f}% | {100 * w['block_mean']:.2f}% / "
              f"{100 * w['block_p95']:.2f}% / {100 * w['block_worst']:.1f}% "
              f"| {'pass' if r['passed'] else 'FAIL'} (< {100 * r['threshold']:.0f}%) |")
PY
echo "mitsuba_crosscheck: $([ $status -eq 0 ] && echo passed || echo FAILED) in $((SECONDS - start)) s"
exit $status
