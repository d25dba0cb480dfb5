#!/usr/bin/env bash
# Runs every built fuzz target once over each input of tests/fuzz/regressions/TARGET/ (and, with
# --corpus, also over tests/fuzz/corpus/TARGET/): tests/fuzz/regress.sh [--corpus] [BUILD].
# Prints 'N passed, N failed' and exits non-zero if any input crashes, hangs (30 s; 150 s for the mesher) or fails.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
dirs=(regressions)
if [[ "${1:-}" == --corpus ]]; then dirs+=(corpus); shift; fi
build="${1:-$root/build-fuzz}"
passed=0 failed=0
for target in fuzz_scene_loader fuzz_mesh_reader fuzz_mesher; do
    exe="$build/$target"
    if [[ ! -x "$exe" ]]; then echo "regress.sh: $exe missing: run tests/fuzz/build.sh" >&2; exit 1; fi
    for d in "${dirs[@]}"; do
        for input in "$root/tests/fuzz/$d/$target"/*; do
            [[ -f "$input" ]] || continue
            # The mesher's slowest kept input (an accepted blow-up: 34,755 triangles) takes
            # 30-70 s under ASan on a loaded machine; the hang it was kept beside took hours.
            timeout=30
            [[ $target == fuzz_mesher ]] && timeout=150
            if out="$("$exe" -timeout=$timeout -rss_limit_mb=2048 "$input" 2>&1)"; then
                passed=$((passed + 1))
            else
                failed=$((failed + 1))
                echo "FAILED: $target ${input#$root/}"
                echo "$out" | grep -E "ERROR|FINDING|SUMMARY|runtime error|timeout" | head -5
            fi
        done
    done
done
echo "$passed passed, $failed failed"
(( failed == 0 ))
