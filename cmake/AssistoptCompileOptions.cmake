# Warnings and CPU flags shared by every assistopt target (applied per target, never globally).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native ASSISTOPT_HAS_MARCH_NATIVE)

function(assistopt_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(ASSISTOPT_NATIVE AND ASSISTOPT_HAS_MARCH_NATIVE)
    # AVX-512 is left out: Eigen 3.4's AVX-512 kernels trigger false
    # -Wmaybe-uninitialized / -Warray-bounds in GCC 12 (PR 105593). Where it was measured
    # to pay (the float inference step, core/inference_lstm.cc: 0.55 -> 0.50 us) it is
    # compiled per function with target attributes and chosen at run time by CPUID.
    # PRIVATE: the ISA is this build's business; a consumer compiles for its own CPU.
    target_compile_options(${target} PRIVATE -march=native -mno-avx512f)
  endif()
  # Eigen's alignment decides the layout of fixed-size members (JointVector, Isometry3d,
  # ...) that cross the library boundary, and it follows the ISA (16 bytes for SSE, 32
  # for AVX). Pinned PUBLIC to 16 so the libraries and every consumer agree whatever
  # -march each uses (AVX loads need no 32-byte alignment on the CPUs that have AVX).
  # Heap blocks still follow the ISA (Eigen aligns them to 32 bytes under AVX and then
  # frees them its own way, but trusts plain malloc at 16 bytes: a block allocated in the
  # library and freed by an SSE consumer was a double free), so Eigen's own aligned
  # allocator, which frees any alignment correctly, is used on both sides.
  target_compile_definitions(${target} PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16
                                              EIGEN_MALLOC_ALREADY_ALIGNED=0)
endfunction()

# The robot side's results are simulations, which amplify a last-bit difference into another
# trajectory within seconds. With GCC's default -ffp-contract=fast, whether a * b + c becomes
# one FMA depends on inlining, so an edit elsewhere in a file (a new branch, a new function)
# moved every committed washing result by rounding (2026-12-18: the implicit grasp's code in
# ApplyGrasp changed the unchanged explicit path's efforts in the 15th digit). Without
# contraction a result depends on the arithmetic written, not on the optimiser's choices.
# Core and the toy game keep contraction: their committed results were made with it.
function(assistopt_reproducible_fp target)
  target_compile_options(${target} PRIVATE -ffp-contract=off)
endfunction()
