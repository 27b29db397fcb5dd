#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and reproduces
# the paper's path-planning table with the default config and with the variant
# that reaches the paper's BP u and p row, side by side (results/toy2d/summary.md).
#   scripts/run.sh [extra args for `assistopt toy2d reproduce`]   e.g. --quick
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs" --target assistopt
# The paper read literally, then the variant that works (selected on validation, checked on new
# data), then both in one table (issue 12 item 9).
build/experiments/assistopt toy2d reproduce --config experiments/toy2d/paper.yaml --out results/toy2d "$@"
build/experiments/assistopt toy2d reproduce --config experiments/toy2d/checks/new_data.yaml \
  --out results/toy2d/new_data "$@"
build/experiments/assistopt toy2d summary --results results/toy2d results/toy2d/new_data \
  --out results/toy2d/summary.md
