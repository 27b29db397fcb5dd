# Warnings and CPU flags shared by every assistopt target (applied per target, never globally).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native ASSISTOPT_HAS_MARCH_NATIVE)

function(assistopt_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(ASSISTOPT_NATIVE AND ASSISTOPT_HAS_MARCH_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC 12 reports a false -Wmaybe-uninitialized inside its own
      # avx512fintrin.h when Eigen vectorises with AVX-512 (GCC PR 105593).
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
endfunction()
