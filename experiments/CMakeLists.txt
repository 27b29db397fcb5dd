# The experiment programs: a library of reproductions (used by the CLI and the
# end-to-end tests), the `assistopt` CLI (one *_cli.cc per module, registered at
# start-up) and the Google Benchmark binary `assistopt_bench` (one *_bench.cc per module;
# `assistopt_bench_libtorch`, its LibTorch peer, where LibTorch is found).
find_package(CLI11 2.0 CONFIG REQUIRED)
find_package(yaml-cpp 0.6 REQUIRED)

set(experiment_sources run_record.cc plot_script.cc config_keys.cc train_model.cc)
set(cli_sources main.cc solvers_cli.cc)
set(bench_sources bench/core_bench.cc bench/solvers_bench.cc)
set(module_libs assistopt::core assistopt::solvers)
if(ASSISTOPT_WITH_TOY2D)
  list(APPEND experiment_sources toy2d_config.cc toy2d_experiment.cc toy2d_reproduce.cc sweep.cc sweep_report.cc sweep_shard.cc)
  list(APPEND cli_sources toy2d_cli.cc sweep_cli.cc)
  list(APPEND bench_sources bench/toy2d_bench.cc)
  list(APPEND module_libs assistopt::toy2d)
endif()
if(ASSISTOPT_WITH_ROBOT)
  list(APPEND experiment_sources robot_demo.cc robot_collect.cc robot_prepare.cc robot_prepare_config.cc
       robot_prepare_report.cc robot_dirt_eval.cc robot_p_floor.cc robot_wash.cc robot_ablation.cc
       robot_summary.cc)
  list(APPEND cli_sources robot_cli.cc)
  list(APPEND bench_sources bench/robot_bench.cc)
  list(APPEND module_libs assistopt::robot assistopt::robot_sim assistopt::washing)
endif()

set(libs)
foreach(l ${module_libs})
  if(TARGET ${l})
    list(APPEND libs ${l})
  endif()
endforeach()

add_library(assistopt_experiments STATIC ${experiment_sources})
assistopt_target_defaults(assistopt_experiments)
target_include_directories(assistopt_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(assistopt_experiments PRIVATE ASSISTOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(assistopt_experiments PUBLIC ${libs} nlohmann_json::nlohmann_json PRIVATE yaml-cpp)

add_executable(assistopt ${cli_sources})
assistopt_target_defaults(assistopt)
target_link_libraries(assistopt PRIVATE assistopt_experiments CLI11::CLI11)
assistopt_link_fast_allocator(assistopt)
install(TARGETS assistopt RUNTIME DESTINATION bin)

if(ASSISTOPT_BUILD_BENCHMARKS AND bench_sources)
  find_package(benchmark 1.5 REQUIRED)
  add_executable(assistopt_bench ${bench_sources})
  assistopt_target_defaults(assistopt_bench)
  target_link_libraries(assistopt_bench PRIVATE assistopt_experiments benchmark::benchmark benchmark::benchmark_main)
  assistopt_link_fast_allocator(assistopt_bench)

  # The LibTorch peer (issue 13): the same model and work in LibTorch under the same
  # benchmark names, run beside assistopt_bench by scripts/bench_peer.sh. Optional: built
  # only where LibTorch's CMake config is found (Debian libtorch-dev,
  # `scripts/setup.sh --with-libtorch`). Its own folder keeps Torch's find-module variables
  # out of this one.
  option(ASSISTOPT_BENCH_LIBTORCH "Build assistopt_bench_libtorch when LibTorch is found" ON)
  if(ASSISTOPT_BENCH_LIBTORCH)
    add_subdirectory(bench)
  endif()
endif()
