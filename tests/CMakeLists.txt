add_subdirectory(core)
if(ASSISTOPT_WITH_SOLVERS)
  add_subdirectory(solvers)
endif()
if(ASSISTOPT_WITH_TOY2D)
  add_subdirectory(toy2d)
endif()
if(ASSISTOPT_WITH_ROBOT)
  add_subdirectory(robot)
  if(TARGET assistopt_robot_ros)
    add_subdirectory(robot_ros)
  endif()
endif()

# Every C++ source is clang-format clean (issue 12 item 8).
add_test(NAME format.ClangFormatClean COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format.ClangFormatClean PROPERTIES LABELS format SKIP_RETURN_CODE 77)
# Every figure is drawn by a matplotlib script in plots/ from the data a command wrote (issue 12
# item 7): each script on a tiny fixture, plots/redraw.py, and bad input named; skipped (77)
# without python3-matplotlib.
foreach(case Toy2dFigures Tradeoff DemoEfforts LearningCurves WashingFigures Redraw BadInputIsNamed)
  add_test(NAME plots.${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plots/check_plots.sh ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(plots.${case} PROPERTIES LABELS plots SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()
# The executables allocate through tcmalloc where the build found it (issue 13: Ipopt's
# per-solve objects); skipped (77) where it did not.
add_test(NAME allocator.ExecutablesBindMallocToTcmalloc
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/allocator/check_allocator.sh $<TARGET_FILE:assistopt>
          "$<$<AND:$<BOOL:${ASSISTOPT_TCMALLOC}>,$<NOT:$<BOOL:${ASSISTOPT_SANITIZE}>>>:${ASSISTOPT_TCMALLOC_LIBRARY}>")
set_tests_properties(allocator.ExecutablesBindMallocToTcmalloc PROPERTIES LABELS tooling SKIP_RETURN_CODE 77)
# The installed package config works for a consumer (find_package(assistopt)).
add_test(NAME install.ConsumerBuildsAgainstTheInstalledPackage
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -DGENERATOR=${CMAKE_GENERATOR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer_test.cmake)
set_tests_properties(install.ConsumerBuildsAgainstTheInstalledPackage PROPERTIES LABELS install TIMEOUT 300)
# The LibTorch peer benchmark runs (its self-check against assistopt included), where it is
# built (LibTorch found, issue 13).
if(TARGET assistopt_bench_libtorch)
  add_test(NAME bench.LibtorchPeerSelfCheckAndSmokeRun
    COMMAND assistopt_bench_libtorch --benchmark_min_time=0.001
            --benchmark_filter=BM_ModelStep/39|BM_ControlStep/history:1/)
  set_tests_properties(bench.LibtorchPeerSelfCheckAndSmokeRun PROPERTIES LABELS bench TIMEOUT 120
    ENVIRONMENT "OMP_NUM_THREADS=1")
endif()
if(ASSISTOPT_WITH_SOLVERS)
  add_subdirectory(experiments)
endif()

if(ASSISTOPT_FUZZ)
  add_subdirectory(fuzz)
endif()
