#!/usr/bin/env bash
# Every C++ source of the project is clang-format clean (.clang-format: Google style,
# 100 columns). Fails naming the files that drift; `clang-format -i FILE` fixes one.
# Exit 77 (ctest: skipped) when clang-format is missing (scripts/setup.sh installs it).
# Usage: check_format.sh SOURCE_DIR
set -euo pipefail
cd "$1"
if ! command -v clang-format > /dev/null; then
  echo "SKIPPED: clang-format not found (scripts/setup.sh installs it)"
  exit 77
fi
mapfile -t files < <(find core experiments robot solvers tests toy2d -name '*.cc' -o -name '*.h' | sort)
drift=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" > /dev/null 2>&1 || drift+=("$f")
done
if ((${#drift[@]})); then
  echo "FAILED: ${#drift[@]} of ${#files[@]} files are not clang-format clean (clang-format -i FILE):"
  printf '  %s\n' "${drift[@]}"
  exit 1
fi
echo "all ${#files[@]} C++ files are clang-format clean ($(clang-format --version))"
