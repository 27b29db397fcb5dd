#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and reproduces
# the paper's path-planning table with the default config.
#   scripts/run.sh [extra args for `assistopt toy2d reproduce`]   e.g. --quick
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs" --target assistopt
build/experiments/assistopt toy2d reproduce --config experiments/toy2d/paper.yaml --out results/toy2d "$@"
