#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything and
# runs the whole CTest suite (plus the install/consumer check), then the same unit
# tests under ASan + UBSan and the libFuzzer targets (scripts/test_sanitized.sh; a
# second build folder, about 10 minutes on 2 cores; ASSISTOPT_SKIP_SANITIZED=1 skips it).
#   scripts/test.sh [ctest args...]     e.g. scripts/test.sh -L core
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
(cd build && ctest --output-on-failure -j"$jobs" "$@")
if [[ "${ASSISTOPT_SKIP_SANITIZED:-0}" != 1 ]]; then
  scripts/test_sanitized.sh "$@"
fi
