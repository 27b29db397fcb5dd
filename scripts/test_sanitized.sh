#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer, and the libFuzzer
# targets for a bounded time (issue 15). A separate build folder (build-sanitize, clang,
# RelWithDebInfo-like -O1); the PR2 task is left out (MuJoCo, OpenCV and ROS are not
# instrumented, and its tests take minutes under ASan): core, solvers, toy2d and the
# experiments' loaders are what reads untrusted files.
#   scripts/test_sanitized.sh [ctest args...]     e.g. -L fuzz
# Called by scripts/test.sh after the main suite; needs clang and libclang-rt (setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang++ > /dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a > /dev/null 2>&1; then
  echo "test_sanitized: clang++ or libFuzzer (libclang-rt-*-dev) is missing; run scripts/setup.sh" >&2
  exit 1
fi
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DCMAKE_CXX_COMPILER=clang++ -DASSISTOPT_FUZZ=ON -DASSISTOPT_WITH_ROBOT=OFF \
  -DASSISTOPT_BUILD_BENCHMARKS=OFF -DASSISTOPT_NATIVE=OFF
cmake --build build-sanitize -j"$jobs"
cd build-sanitize
# The install/consumer test builds a consumer against the installed package, the cluster
# test starts a SLURM and runs the CLI under it: nothing in either is sanitizer-specific
# (the shard code's unit tests run here), and the main suite runs both.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions="$PWD/../tests/sanitizers/lsan.supp" \
  ctest --output-on-failure -j"$jobs" -E '^(install|cluster)\.' "$@"
