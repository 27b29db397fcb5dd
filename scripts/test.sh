#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything and
# runs the whole CTest suite (plus the install/consumer check).
#   scripts/test.sh [ctest args...]     e.g. scripts/test.sh -L core
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
cd build
ctest --output-on-failure -j"$jobs" "$@"
