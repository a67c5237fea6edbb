#!/usr/bin/env bash
# Formats the project's C++ with clang-format 14 and .clang-format.
#   tools/format.sh            rewrite every file in place
#   tools/format.sh --check    change nothing; list the files that differ and exit 1
set -euo pipefail
cd "$(dirname "$0")/.."
# Tracked files and new ones not yet added (but not what .gitignore leaves out).
mapfile -t files < <(git ls-files --cached --others --exclude-standard \
  'include/*.h' 'src/*.h' 'src/*.cpp' 'tests/*.h' 'tests/*.cpp')
if [ "${1:-}" = "--check" ]; then
  bad=()
  for f in "${files[@]}"; do
    clang-format-14 --style=file "$f" | cmp -s - "$f" || bad+=("$f")
  done
  if [ ${#bad[@]} -gt 0 ]; then
    printf 'format: differs from clang-format: %s\n' "${bad[@]}" >&2
    echo "format: run tools/format.sh" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files as clang-format leaves them"
else
  clang-format-14 --style=file -i "${files[@]}"
fi
