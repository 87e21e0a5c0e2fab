#!/usr/bin/env bash
# Checks that every C++ file of the repository follows .clang-format (Google style, 100
# columns), as CI does; with --fix, reformats them instead. Generated files are left out.
#   scripts/check-format.sh [--fix]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format >/dev/null; then
  echo "check-format: clang-format is not installed (scripts/install-deps.sh test)" >&2
  exit 1
fi
# tests/bench/peak/peak_*.cpp: written by generate_peak_loops.py, one asm block per line.
mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' |
                     grep -v '^tests/bench/peak/peak_' | while read -r f; do
                       [ -f "$f" ] && echo "$f"; done)
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  echo "check-format: ${#files[@]} files formatted"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -ne 0 ]; then
  echo "check-format: ${#bad[@]} of ${#files[@]} files differ from .clang-format:" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "check-format: see the changes with 'clang-format FILE | diff FILE -'," \
       "apply them with scripts/check-format.sh --fix" >&2
  exit 1
fi
echo "check-format: all ${#files[@]} C++ files follow .clang-format"
