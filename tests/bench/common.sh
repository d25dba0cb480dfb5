# What the bench scripts share: option values, the checks of their arguments, one timed run of
# dmesh, and the processor's name. Sourced (not run) after the script sets `me` to its name for
# messages; sets `root` to the repository root.

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

# bench_need OPTION COUNT: exit 2 unless the option has a value (COUNT is the caller's $#).
bench_need() {
  [[ $2 -ge 2 ]] || { echo "$me: $1 needs a value" >&2; exit 2; }
}

# bench_positive NAME VALUE: exit 2 unless VALUE is a positive integer.
bench_positive() {
  [[ "$2" =~ ^[1-9][0-9]*$ ]] || { echo "$me: $1 must be a positive integer, got '$2'" >&2; exit 2; }
}

# bench_tools DMESH: exit 1 unless DMESH is an executable file and /usr/bin/time exists.
bench_tools() {
  if [[ ! -x "$1" || -d "$1" ]]; then
    echo "$me: dmesh binary not found or not executable: $1" >&2
    exit 1
  fi
  if [[ ! -x /usr/bin/time ]]; then
    echo "$me: /usr/bin/time is required (Debian package 'time')" >&2
    exit 1
  fi
}

# bench_run DIR WHAT COMMAND...: runs COMMAND with its output in DIR/stdout and DIR/stderr, its
# peak resident memory (KB) in DIR/maxrss and its start and end times in DIR/wall; on failure
# prints WHAT, the exit status and the end of stderr, and exits 1.
bench_run() {
  local dir=$1 what=$2 start end status=0
  shift 2
  start=$(date +%s.%N)
  /usr/bin/time -f %M -o "$dir/maxrss" "$@" >"$dir/stdout" 2>"$dir/stderr" || status=$?
  end=$(date +%s.%N)
  if [[ $status -ne 0 ]]; then
    echo "$me: $what failed (exit $status):" >&2
    tail -n 20 "$dir/stderr" >&2 || true
    tail -n 2 "$dir/maxrss" >&2 2>/dev/null || true
    exit 1
  fi
  printf '%s %s\n' "$start" "$end" >"$dir/wall"
}

# bench_wrote FILE WHAT: exit 1 unless dmesh wrote FILE (not empty).
bench_wrote() {
  [[ -s "$1" ]] || { echo "$me: dmesh wrote no $1 for $2" >&2; exit 1; }
}

# bench_cpu: the processor's model name (or the machine type).
bench_cpu() {
  local cpu
  cpu=$(grep -m1 '^model name' /proc/cpuinfo 2>/dev/null | sed 's/^[^:]*:[[:space:]]*//' || true)
  [[ -n "$cpu" ]] || cpu=$(uname -m)
  printf '%s\n' "$cpu"
}
