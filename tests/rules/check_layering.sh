#!/usr/bin/env bash
# The room graph, checked on the sources: each room may include its own headers and those of the
# rooms listed for it (lower layers), nothing else; only the mesher may include CGAL; only
# io/gltf_writer.cpp (the glTF writer) and io/texture_image.cpp (tinygltf's image decoder, for
# the mean colour of textures) include tiny_gltf.h; only io/scene_assimp.cpp includes Assimp's
# headers (one translation unit sees each library). The build enforces the other half (a room's
# internal headers are not on anyone else's include path).
# Usage: check_layering.sh SOURCE_DIR
set -euo pipefail
cd "$1"

declare -A allowed=(
  [core]="core"
  [mesher]="core mesher"
  [solver]="core solver"
  [io]="core solver io"
  [check]="core mesher solver check"
  [viewer]="core solver viewer"
  [pipeline]="core mesher solver viewer pipeline"
  [study]="core mesher solver viewer pipeline study"
  [cli]="core mesher solver io check viewer pipeline study cli"
)

status=0
for room in "${!allowed[@]}"; do
  while IFS= read -r -d '' file; do
    while IFS= read -r inc; do
      target=${inc%%/*}
      if [[ " ${allowed[$room]} " != *" $target "* ]]; then
        echo "$file: includes \"$inc\": room $room may include only: ${allowed[$room]}"
        status=1
      fi
    done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\/[^"]*\)".*/\1/p' "$file")
    if [[ $room != mesher ]] && grep -Eq '^[[:space:]]*#[[:space:]]*include[[:space:]]*<CGAL/' "$file"; then
      echo "$file: includes CGAL: only the mesher may"
      status=1
    fi
    if [[ $file != io/gltf_writer.cpp && $file != io/texture_image.cpp ]] && grep -Eq '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]tiny_gltf' "$file"; then
      echo "$file: includes tiny_gltf.h: only io/gltf_writer.cpp and io/texture_image.cpp may"
      status=1
    fi
    if [[ $file != io/scene_assimp.cpp ]] && grep -Eq '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]assimp/' "$file"; then
      echo "$file: includes Assimp: only io/scene_assimp.cpp may"
      status=1
    fi
  done < <(find "$room" \( -name '*.cpp' -o -name '*.h' \) -print0)
done
exit $status
