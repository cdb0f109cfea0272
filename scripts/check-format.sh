#!/usr/bin/env bash
# Fails when a C++ file tracked by git differs from what clang-format-14 makes
# of it with the repository's .clang-format. Fix with:
#   git ls-files '*.h' '*.cc' | xargs clang-format-14 -i
# Usage: bash scripts/check-format.sh [REPO_ROOT]
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"
CLANG_FORMAT=${CLANG_FORMAT:-clang-format-14}
command -v "$CLANG_FORMAT" >/dev/null || { echo "check-format: $CLANG_FORMAT not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.h' '*.cc')
"$CLANG_FORMAT" --dry-run --Werror "${files[@]}"
echo "check-format: ok (${#files[@]} files)"
