// The build whose Eigen arithmetic core's bit-exact AVX-512 kernels copy (training_kernels.cc,
// control_kernels.cc; private to core): Eigen 3.4.0's AVX code with FMA, which
// -march=native -mno-avx512f gives on the machines this project runs on. Any other Eigen
// configuration computes differently, and the kernels are then not compiled at all.
#pragma once

#include <Eigen/Core>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) &&    \
    defined(EIGEN_VECTORIZE_AVX) && defined(EIGEN_VECTORIZE_FMA) &&        \
    !defined(EIGEN_VECTORIZE_AVX512) && EIGEN_VERSION_AT_LEAST(3, 4, 0) && \
    !EIGEN_VERSION_AT_LEAST(3, 4, 1)
#include <immintrin.h>
#define ASSISTOPT_EIGEN_EXACT_KERNELS 1
// The kernels' own ISA, per function (the library is built without AVX-512).
#define ASSISTOPT_AVX512 __attribute__((target("avx512f")))
#else
#define ASSISTOPT_EIGEN_EXACT_KERNELS 0
#endif

namespace assistopt::core::internal {

// True when this build is the one copied and the CPU has AVX-512F.
inline bool EigenExactKernelsAvailable() {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  static const bool available = __builtin_cpu_supports("avx512f");
  return available;
#else
  return false;
#endif
}

}  // namespace assistopt::core::internal
