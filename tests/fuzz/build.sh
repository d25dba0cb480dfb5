#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) into OUT (default build-fuzz/, relative to
# the repository root): OUT/fuzz_scene_loader, OUT/fuzz_mesh_reader, OUT/fuzz_mesher.
# Object files are kept in OUT/obj and rebuilt only when a source or header is newer; a target
# is relinked only when one of its objects is newer.
# JOBS (default 1) compiles that many files at once; everything runs under `nice -n 10`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="${1:-$root/build-fuzz}"
mkdir -p "$out/obj"
out="$(cd "$out" && pwd)"
CXX="${CXX:-clang++}"
JOBS="${JOBS:-1}"
command -v "$CXX" >/dev/null || { echo "build.sh: $CXX not found (apt-get install -y clang libclang-rt-14-dev)" >&2; exit 1; }

san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
rooms=(); for r in core io mesher solver; do rooms+=(-I"$root/$r/include"); done
common=(-std=c++17 -O1 -g $san "${rooms[@]}" -I"$root" -I"$root/tests/fuzz"
        -DBOOST_ALL_NO_LIB -DCGAL_USE_GMPXX=1 -frounding-math
        -Wall -Wextra -Wno-unused-parameter)

# source -> object (project code and the harnesses: -fsanitize=fuzzer-no-link adds coverage)
declare -A objOf
sources=(io/scene_obj.cpp core/text_file.cpp mesher/exact_scene.cpp mesher/critical_curves.cpp
         mesher/contacts.cpp mesher/visibility_clipping.cpp
         mesher/event_context.cpp mesher/eee_curves.cpp mesher/receiver_mesh.cpp mesher/mesher.cpp
         io/mesh_obj_writer.cpp io/mesh_obj_reader.cpp
         tests/fuzz/fuzz_scene_loader.cpp
         tests/fuzz/fuzz_mesh_reader.cpp tests/fuzz/fuzz_mesher.cpp)
headers=("$root"/mesher/*.h "$root"/*/include/*/*.h "$root"/tests/fuzz/*.h)
pids=()
for src in "${sources[@]}"; do
    obj="$out/obj/$(echo "$src" | tr / _).o"
    objOf[$src]="$obj"
    stale=0
    [[ -f "$obj" && "$obj" -nt "$root/$src" ]] || stale=1
    for h in "${headers[@]}"; do [[ "$h" -nt "$obj" ]] && stale=1; done
    [[ $stale == 1 ]] || continue
    echo "compiling $src"
    nice -n 10 "$CXX" "${common[@]}" -fsanitize=fuzzer-no-link -c "$root/$src" -o "$obj.tmp" &&
        mv "$obj.tmp" "$obj" &
    pids+=($!)
    if (( ${#pids[@]} >= JOBS )); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p"; done
for src in "${sources[@]}"; do [[ -f "${objOf[$src]}" ]] || { echo "build.sh: $src failed" >&2; exit 1; }; done

link() {  # target objects... (libs); relinked only when an object is newer
    local target=$1; shift
    local a stale=0
    [[ -f "$out/$target" ]] || stale=1
    for a in "$@"; do [[ "$a" == *.o && "$a" -nt "$out/$target" ]] && stale=1; done
    [[ $stale == 1 ]] || return 0
    echo "linking $target"
    nice -n 10 "$CXX" $san -fsanitize=fuzzer "$@" -o "$out/$target"
}
loader=("${objOf[io/scene_obj.cpp]}" "${objOf[core/text_file.cpp]}")
link fuzz_scene_loader "${objOf[tests/fuzz/fuzz_scene_loader.cpp]}" "${loader[@]}"
link fuzz_mesh_reader "${objOf[tests/fuzz/fuzz_mesh_reader.cpp]}" "${objOf[io/mesh_obj_reader.cpp]}" "${loader[@]}"
link fuzz_mesher "${objOf[tests/fuzz/fuzz_mesher.cpp]}" "${objOf[mesher/exact_scene.cpp]}" \
    "${objOf[mesher/critical_curves.cpp]}" "${objOf[mesher/contacts.cpp]}" \
    "${objOf[mesher/visibility_clipping.cpp]}" "${objOf[mesher/event_context.cpp]}" \
    "${objOf[mesher/eee_curves.cpp]}" "${objOf[mesher/receiver_mesh.cpp]}" \
    "${objOf[mesher/mesher.cpp]}" "${objOf[io/mesh_obj_writer.cpp]}" "${loader[@]}" -ltbb \
    -lmpfr -lgmpxx -lgmp
echo "built into $out"
