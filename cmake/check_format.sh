#!/usr/bin/env bash
# The C++ sources against .clang-format (clang-format 14, the version Debian 12 ships):
#   cmake/check_format.sh [--fix]
# Lists the files git tracks (every *.h and *.cpp outside generated code; outside a git
# checkout, every such file below the repository), and fails naming each one clang-format
# would change. --fix rewrites them instead.
set -euo pipefail
cd "$(dirname "$0")/.."
formatter=${CLANG_FORMAT:-clang-format-14}
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
    mapfile -t files < <(git ls-files '*.h' '*.cpp' | grep -v '\.pb\.')
else
    mapfile -t files < <(find . -path './build*' -prune -o \( -name '*.h' -o -name '*.cpp' \) \
                              -print | grep -v '\.pb\.')
fi
if [ "${1:-}" = "--fix" ]; then
    "$formatter" -i "${files[@]}"
    exit 0
fi
bad=0
for f in "${files[@]}"; do
    if ! "$formatter" --dry-run -Werror "$f" > /dev/null 2>&1; then
        echo "check-format: $f is not formatted as .clang-format says (cmake/check_format.sh --fix)"
        bad=$((bad + 1))
    fi
done
[ $bad -eq 0 ] || exit 1
echo "check-format: ${#files[@]} files formatted as .clang-format says"
