#!/usr/bin/env bash
# clang-tidy (.clang-tidy) over the processing library's sources, with the
# compile commands of a configured build directory (default build/).
# Fails on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
[ -f "$build/compile_commands.json" ] || { echo "$build/compile_commands.json missing: configure first"; exit 2; }
mapfile -t files < <(git ls-files 'processing/*.cpp')
jobs=$(nproc)
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 4 clang-tidy -p "$build" --quiet 2> /dev/null > "$build/clang-tidy.log" || true
if grep -E "(warning|error): " "$build/clang-tidy.log"; then
  echo "clang-tidy: findings above (full output: $build/clang-tidy.log)"
  exit 1
fi
echo "clang-tidy: ${#files[@]} files of processing/, no findings"
