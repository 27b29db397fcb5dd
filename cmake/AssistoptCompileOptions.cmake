# Warnings and CPU flags shared by every assistopt target (applied per target, never globally).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native ASSISTOPT_HAS_MARCH_NATIVE)

function(assistopt_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(ASSISTOPT_NATIVE AND ASSISTOPT_HAS_MARCH_NATIVE)
    # AVX-512 is left out: Eigen 3.4's AVX-512 kernels trigger false
    # -Wmaybe-uninitialized / -Warray-bounds in GCC 12 (PR 105593), and at our
    # sizes (vectors of 7 to 156 entries) the wider registers were not measured.
    # PUBLIC: Eigen's alignment (and so the layout of objects that cross the
    # library boundary) depends on the ISA, so every consumer must use the same
    # flags; an installed consumer built without them crashes.
    target_compile_options(${target} PUBLIC -march=native -mno-avx512f)
  endif()
endfunction()
