# Sanitizer and fuzzing builds (issue 15). Both are separate build folders, never the
# Release build the results come from:
#   ASSISTOPT_SANITIZE=ON  compiles and links everything with -fsanitize=address,undefined
#                          (the unit tests then run under ASan + UBSan; any report fails them)
#   ASSISTOPT_FUZZ=ON      (clang only) also instruments the code for libFuzzer and builds the
#                          fuzz targets of tests/fuzz (CTest label `fuzz`)
# scripts/test_sanitized.sh configures, builds and runs such a folder.
option(ASSISTOPT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ASSISTOPT_FUZZ "Build the libFuzzer targets (clang; implies ASSISTOPT_SANITIZE)" OFF)

if(ASSISTOPT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ASSISTOPT_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(ASSISTOPT_SANITIZE ON)
endif()

if(ASSISTOPT_SANITIZE)
  # Globally, so the libraries, the tests and the fuzz targets agree on the instrumentation.
  # -fno-sanitize-recover: a UBSan finding stops the process, so the test fails.
  set(_assistopt_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  if(ASSISTOPT_FUZZ)
    list(APPEND _assistopt_san -fsanitize=fuzzer-no-link)
  endif()
  add_compile_options(${_assistopt_san})
  add_link_options(-fsanitize=address,undefined)
endif()
