#!/usr/bin/env bash
# Fails when a C++ source is not as clang-format (.clang-format) writes it.
# tools/format-exempt.txt lists the files written before the check existed;
# a file leaves the list when it is formatted (tools/check-format.sh --fix
# FILE... formats and un-lists them), and a new file is never on it.
set -euo pipefail
cd "$(dirname "$0")/.."
exempt=tools/format-exempt.txt
if [ "${1:-}" = --fix ]; then
  shift
  for f in "$@"; do
    clang-format -i "$f"
    grep -vxF "$f" "$exempt" > "$exempt.new" || true
    mv "$exempt.new" "$exempt"
  done
  exit 0
fi
bad=0
checked=0
while IFS= read -r f; do
  grep -qxF "$f" "$exempt" && continue
  checked=$((checked + 1))
  if ! clang-format --dry-run --Werror "$f" > /dev/null 2>&1; then
    echo "$f: not clang-formatted (run tools/check-format.sh --fix $f)"
    bad=$((bad + 1))
  fi
done < <(git ls-files '*.cpp' '*.hpp')
while IFS= read -r f; do
  [ -e "$f" ] || { echo "$exempt names $f, which does not exist: take it off"; bad=$((bad + 1)); }
done < "$exempt"
echo "format: $checked files checked, $(wc -l < "$exempt") exempt, $bad wrong"
[ "$bad" -eq 0 ]
