#!/usr/bin/env bash
# Checks the C++ sources against .clang-format without changing them: prints each file that
# clang-format would change and exits 1 when there is one. `scripts/check-format.sh --fix`
# reformats those files in place instead. Files: every tracked .h/.cpp under core, device, fit,
# app, tests and bench (or the files given as arguments).
set -euo pipefail
cd "$(dirname "$0")/.."

fix=0
if [ "${1:-}" = "--fix" ]; then fix=1; shift; fi
command -v clang-format >/dev/null || { echo "check-format: clang-format is not installed (scripts/install-deps.sh)" >&2; exit 2; }

if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files -- 'core/*.h' 'core/*.cpp' 'device/*.h' 'device/*.cpp' 'fit/*.h' 'fit/*.cpp' \
                                       'app/*.h' 'app/*.cpp' 'tests/*.h' 'tests/*.cpp' 'bench/*.h' 'bench/*.cpp')
fi

bad=0
for f in "${files[@]}"; do
  if [ $fix -eq 1 ]; then
    clang-format -i --style=file "$f"
  elif ! clang-format --style=file --dry-run -Werror "$f" >/dev/null 2>&1; then
    echo "check-format: $f is not formatted (scripts/check-format.sh --fix $f)"
    bad=1
  fi
done
exit $bad
