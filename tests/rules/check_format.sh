#!/usr/bin/env bash
# Every C++ file of the tree is formatted as .clang-format says (clang-format --dry-run
# --Werror). Usage: check_format.sh SOURCE_DIR
set -euo pipefail
cd "$1"

command -v clang-format > /dev/null || { echo "clang-format is not installed"; exit 1; }
files=()
while IFS= read -r f; do
  files+=("$f")
done < <(find core io mesher solver check viewer pipeline study cli tests \
              \( -name '*.cpp' -o -name '*.h' \) -not -path '*/fixtures/*' | sort)
clang-format --dry-run --Werror "${files[@]}"
echo "${#files[@]} files formatted"
