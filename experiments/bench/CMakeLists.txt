# assistopt_bench_libtorch: the LibTorch peer of assistopt_bench (issue 13), the same model
# and work under the same benchmark names (libtorch_bench.cc). Built only where LibTorch's
# CMake config is found (Debian libtorch-dev: `scripts/setup.sh --with-libtorch`); without it
# the normal build only prints that the peer is skipped. assistopt_bench itself is defined
# in ../CMakeLists.txt. This folder's scope keeps Torch's find-module variables (Caffe2,
# gflags, glog, protobuf) away from the rest of the build.
find_package(Torch QUIET)
if(NOT Torch_FOUND)
  message(STATUS "assistopt_bench_libtorch skipped: LibTorch not found "
                 "(scripts/setup.sh --with-libtorch installs Debian's libtorch-dev)")
  return()
endif()
message(STATUS "assistopt_bench_libtorch: LibTorch ${Torch_VERSION} (${TORCH_LIBRARY})")
add_executable(assistopt_bench_libtorch libtorch_bench.cc)
assistopt_target_defaults(assistopt_bench_libtorch)
target_include_directories(assistopt_bench_libtorch PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(assistopt_bench_libtorch PRIVATE assistopt::core benchmark::benchmark
                                                       ${TORCH_LIBRARIES})
