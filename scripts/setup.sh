#!/usr/bin/env bash
# Installs every Debian package assistopt needs, idempotently: packages already
# present are skipped and `apt-get update` runs only when something is missing.
# Usage: scripts/setup.sh [--with-libtorch]
#   --with-libtorch  also the LibTorch peer benchmark's packages (Debian libtorch-dev, ~500 MB
#                    with its dependencies, and the single-threaded OpenBLAS that
#                    scripts/bench_peer.sh gives it); not needed to build or test assistopt
set -euo pipefail

with_libtorch=0
for arg in "$@"; do
  case "$arg" in
    --with-libtorch) with_libtorch=1 ;;
    *) echo "usage: scripts/setup.sh [--with-libtorch]" >&2; exit 2 ;;
  esac
done

packages=(
  # toolchain (a bare Debian lacks some of these)
  build-essential g++ cmake ninja-build git pkg-config gfortran ca-certificates
  # core, solvers
  libeigen3-dev libnlopt-cxx-dev coinor-libipopt-dev libceres-dev
  # LAPACK (Bunch-Kaufman) behind the dense linear solver Ipopt is given (solvers/internal/dense_ma27.h)
  liblapack-dev
  # the executables' malloc: Ipopt's per-solve objects (cmake/AssistoptAllocator.cmake)
  libtcmalloc-minimal4
  # planning (OMPL's CMake config hard-codes three Boost libraries it does not depend on)
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  # toy game, figures, robot simulator (+ its headless head camera: OSMesa, GL), vision
  libbox2d-dev libcairo2-dev libmujoco-dev libosmesa6-dev libgl-dev libopencv-core-dev libopencv-imgproc-dev
  # tests, benchmarks, CLI, configs, files
  libgtest-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev libyaml-cpp-dev
  # the sanitizer build and the libFuzzer targets (scripts/test_sanitized.sh): clang with
  # its ASan/UBSan/libFuzzer runtimes
  clang libclang-rt-14-dev
  # the format check (tests/format/check_format.sh)
  clang-format
  # figures drawn from the written CSV/JSON (plots/)
  python3-matplotlib
  # the cluster test: a single-node SLURM started by tests/cluster/slurm_sweep_test.sh
  slurm-wlm munge
  # ROS 1 driver backend (robot/ros): roscpp, the standard messages, a master for the
  # loopback tests, rostopic for debugging (docs/pr2_interface.md sec. 2.2; the ros-*
  # .msg sources are for generating the project's own control_msgs)
  libroscpp-dev libsensor-msgs-dev libtrajectory-msgs-dev libactionlib-dev libactionlib-msgs-dev
  libstd-msgs-dev libgeometry-msgs-dev
  python3-rosmaster python3-roslaunch python3-rostopic
  ros-std-msgs ros-geometry-msgs ros-sensor-msgs ros-trajectory-msgs ros-actionlib-msgs
  python3-sensor-msgs python3-trajectory-msgs python3-genmsg python3-gencpp
)
if ((with_libtorch)); then
  # the LibTorch peer of assistopt_bench (experiments/bench/libtorch_bench.cc, issue 13)
  packages+=(libtorch-dev libopenblas0-serial)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$' || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}"
sudo=""
[[ $(id -u) -ne 0 ]] && sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
