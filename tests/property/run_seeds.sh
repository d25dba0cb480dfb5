#!/usr/bin/env bash
# Runs property_test's random-scene check on seeds FIRST .. FIRST+COUNT-1, in chunks of CHUNK
# seeds (default 100) per process (each seed's check runs in its own child process, so a crash
# or a hang is that seed's failure and the run goes on). Failing seeds are written as OBJ+MTL to DMESH_PROPERTY_DUMP
# (default: $TMPDIR/dmesh-property). See tests/property/README.md.
#
#   tests/property/run_seeds.sh FIRST COUNT [CHUNK]
#
# PROPERTY_TEST names the binary (default: build/tests/property_test of this checkout).
# Exit status: 0 if every seed passed, 1 if some failed, 2 on a bad command line.
set -u

if [ $# -lt 2 ] || ! [[ $1 =~ ^[0-9]+$ && $2 =~ ^[0-9]+$ ]] || { [ $# -ge 3 ] && ! [[ $3 =~ ^[1-9][0-9]*$ ]]; }; then
  echo "usage: $0 FIRST COUNT [CHUNK]" >&2
  exit 2
fi
first=$1
count=$2
chunk=${3:-100}
here=$(cd "$(dirname "$0")" && pwd)
bin=${PROPERTY_TEST:-$here/../../build/tests/property_test}
if [ ! -x "$bin" ]; then
  echo "$0: no property_test binary at $bin (build it, or set PROPERTY_TEST)" >&2
  exit 2
fi
export DMESH_PROPERTY_DUMP=${DMESH_PROPERTY_DUMP:-${TMPDIR:-/tmp}/dmesh-property}
mkdir -p "$DMESH_PROPERTY_DUMP"
log=$DMESH_PROPERTY_DUMP/run-$first-$count.log
: >"$log"
test_name="random scenes mesh with the exact invariants and solve to sane values"

failed=()
seed=$first
end=$((first + count))
t0=$(date +%s.%N)
while [ "$seed" -lt "$end" ]; do
  n=$((end - seed < chunk ? end - seed : chunk))
  out=$(DMESH_PROPERTY_SEEDS="$seed:$n" "$bin" "$test_name" 2>&1)
  rc=$?
  printf '%s\n' "$out" >>"$log"
  summary=$(printf '%s\n' "$out" | grep '^property_test: seeds ' || true)
  while read -r s; do
    [ -n "$s" ] && failed+=("$s")
  done < <(printf '%s\n' "$out" | sed -n 's/^property_test: seed \([0-9]*\) FAILED.*/\1/p')
  if [ -n "$summary" ]; then
    echo "$summary"
    seed=$((seed + n))
  else
    # The process died (checks run in child processes, so this should not happen): record the
    # chunk and go on with the next one.
    echo "property_test: the process died on seeds $seed:$n (exit $rc); see $log"
    failed+=("$seed:$n(died)")
    seed=$((seed + n))
  fi
done
t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" -v c="$count" -v f="${#failed[@]}" -v s="$first" -v l="$log" 'BEGIN {
  printf "seeds %d:%d: %d failed, %.1f s, %.3f s per seed (wall clock, with start-up); log %s\n",
         s, c, f, b - a, (b - a) / (c > 0 ? c : 1), l }'
if [ ${#failed[@]} -gt 0 ]; then
  echo "failed seeds: ${failed[*]} (scenes in $DMESH_PROPERTY_DUMP/seed-N.obj)"
  exit 1
fi
exit 0
