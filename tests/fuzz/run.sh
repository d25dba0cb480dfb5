#!/usr/bin/env bash
# Runs one fuzz target for SECONDS on one core: tests/fuzz/run.sh TARGET SECONDS [BUILD]
# (BUILD defaults to build-fuzz/). The corpus lives in BUILD/corpus/TARGET, seeded from
# tests/fuzz/corpus/TARGET; crashes, timeouts and leaks go to BUILD/artifacts/TARGET/; the
# libFuzzer log is BUILD/logs/TARGET-DATE.log. Extra libFuzzer flags: FUZZ_FLAGS="...".
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
target="${1:?usage: run.sh fuzz_scene_loader|fuzz_mesh_reader|fuzz_mesher SECONDS [BUILD]}"
seconds="${2:?usage: run.sh TARGET SECONDS [BUILD]}"
build="$(cd "${3:-$root/build-fuzz}" && pwd)"
[[ -x "$build/$target" ]] || { echo "run.sh: $build/$target missing: run tests/fuzz/build.sh" >&2; exit 1; }

case "$target" in
    fuzz_scene_loader) flags=(-max_len=16384 -timeout=10 -dict="$root/tests/fuzz/scene_loader.dict") ;;
    fuzz_mesh_reader) flags=(-max_len=16384 -timeout=10 -dict="$root/tests/fuzz/mesh_reader.dict") ;;
    fuzz_mesher) flags=(-max_len=128 -timeout=60) ;;
    *) echo "run.sh: unknown target $target" >&2; exit 1 ;;
esac
corpus="$build/corpus/$target" artifacts="$build/artifacts/$target/" logs="$build/logs"
mkdir -p "$corpus" "$artifacts" "$logs"
cp -n "$root/tests/fuzz/corpus/$target"/* "$corpus"/ 2>/dev/null || true
log="$logs/$target-$(date +%Y%m%d-%H%M%S).log"
echo "run.sh: $target for ${seconds}s, corpus $corpus ($(ls "$corpus" | wc -l) files), log $log"
# -jobs=1 -workers=1: one fuzzing process on one core; it writes fuzz-0.log in the working
# directory, which the parent prints when the job ends (into $log here).
cd "$logs"
rc=0
nice -n 10 "$build/$target" -jobs=1 -workers=1 -max_total_time="$seconds" -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts" "${flags[@]}" ${FUZZ_FLAGS:-} "$corpus" \
    >"$log" 2>&1 || rc=$?
rm -f fuzz-0.log
grep -E "^(stat::|==[0-9]+==ERROR|SUMMARY|FINDING|artifact_prefix|Test unit written|Done )|runtime error" "$log" |
    awk '!seen[$0]++' | head -40 || true
echo "run.sh: corpus now $(ls "$corpus" | wc -l) files; artifacts: $(ls "$artifacts" | wc -l); exit $rc"
exit $rc
