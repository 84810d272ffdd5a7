#!/usr/bin/env bash
# Checks that every C++ file of the repository follows .clang-format (Debian's clang-format).
# Usage: bash scripts/check-format.sh; `clang-format -i FILE` fixes a file it names.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null 2>&1 || { echo "check-format: clang-format not found (scripts/install-deps.sh installs it)"; exit 1; }
git ls-files '*.h' '*.cc' | xargs clang-format --style=file --dry-run -Werror
echo "check-format: $(git ls-files '*.h' '*.cc' | wc -l) files follow .clang-format"
