# libFuzzer targets (issue 15), built only with -DASSISTOPT_FUZZ=ON (clang): the model-file
# loader, the dataset loader and the toy2d YAML config loader. Each runs from its seed
# corpus (corpus/<target>/, in the repository) for a bounded time under ASan + UBSan as a
# CTest test with label `fuzz`; a crash, a sanitizer report, a leak, a timeout of one input
# or an allocation above the RSS limit fails it. New inputs go into the build folder, never
# the repository.
set(ASSISTOPT_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs in CTest")

function(assistopt_fuzz_target name corpus)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  add_test(NAME fuzz.${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
            UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
            $<TARGET_FILE:${name}> -max_total_time=${ASSISTOPT_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -max_len=65536 -print_final_stats=1 -artifact_prefix=${work}/
            ${work}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300
                       FIXTURES_REQUIRED fuzz_work_${name})
  add_test(NAME fuzz.${name}.prepare COMMAND ${CMAKE_COMMAND} -E make_directory ${work}/corpus)
  set_tests_properties(fuzz.${name}.prepare PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_work_${name})
endfunction()

assistopt_fuzz_target(model_loader_fuzz model assistopt::core)
assistopt_fuzz_target(dataset_loader_fuzz dataset assistopt::core)
if(TARGET assistopt_experiments)
  assistopt_fuzz_target(toy2d_config_fuzz toy2d_config assistopt_experiments)
endif()
