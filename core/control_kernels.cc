#include "core/control_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

// Eigen's AVX code with FMA as core/internal/eigen_exact_kernels.h names it (4-double packets).
#include "core/internal/eigen_exact_kernels.h"

namespace assistopt::core::control_kernels {

#if ASSISTOPT_EIGEN_EXACT_KERNELS
namespace {

using Index = std::ptrdiff_t;

// GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h (the unmasked intrinsics'
// _mm512_undefined_pd(), PR 105593): a false positive, silenced for these functions only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// Eigen's pmin / pmax for Packet4d swap their operands (NaN as std::min / std::max).
ASSISTOPT_AVX512 inline __m512d EigenMin(__m512d a, __m512d b) { return _mm512_min_pd(b, a); }
ASSISTOPT_AVX512 inline __m512d EigenMax(__m512d a, __m512d b) { return _mm512_max_pd(b, a); }

// 2^b for 8 exponents b in [-1022, 1023]: b + 1023 in the exponent field.
ASSISTOPT_AVX512 inline __m512d PowerOfTwo(__m256i b) {
  return _mm512_castsi512_pd(
      _mm512_slli_epi64(_mm512_cvtepi32_epi64(_mm256_add_epi32(b, _mm256_set1_epi32(1023))), 52));
}

// Eigen 3.4's pldexp<Packet4d> (AVX/PacketMath.h): e clamped to +-2099 and rounded to int, a
// times 2^b three times and 2^(e - 3b), b = e >> 2, each factor built in the exponent field.
ASSISTOPT_AVX512 inline __m512d EigenLdexp(__m512d a, __m512d exponent) {
  const __m512d max_exponent = _mm512_set1_pd(2099.0);
  const __m512d min_exponent = _mm512_sub_pd(_mm512_setzero_pd(), max_exponent);  // pnegate
  const __m256i e = _mm512_cvtpd_epi32(EigenMin(EigenMax(exponent, min_exponent), max_exponent));
  __m256i b = _mm256_srai_epi32(e, 2);
  __m512d c = PowerOfTwo(b);
  __m512d out = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(a, c), c), c);
  b = _mm256_sub_epi32(_mm256_sub_epi32(_mm256_sub_epi32(e, b), b), b);
  return _mm512_mul_pd(out, PowerOfTwo(b));
}

// Eigen 3.4's pexp_double (GenericPacketMathFunctions.h) on 8 lanes, with GCC's contractions
// of it in this build: x - fx C1 and x - fx C2 as fnmadd.
ASSISTOPT_AVX512 inline __m512d EigenExp(__m512d x_in) {
  __m512d x = EigenMax(EigenMin(x_in, _mm512_set1_pd(709.784)), _mm512_set1_pd(-709.784));
  __m512d fx = _mm512_fmadd_pd(_mm512_set1_pd(1.4426950408889634073599), x, _mm512_set1_pd(0.5));
  fx = _mm512_roundscale_pd(fx, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  x = _mm512_fnmadd_pd(fx, _mm512_set1_pd(0.693145751953125), x);
  x = _mm512_fnmadd_pd(fx, _mm512_set1_pd(1.42860682030941723212e-6), x);
  const __m512d x2 = _mm512_mul_pd(x, x);
  __m512d px = _mm512_set1_pd(1.26177193074810590878e-4);
  px = _mm512_fmadd_pd(px, x2, _mm512_set1_pd(3.02994407707441961300e-2));
  px = _mm512_fmadd_pd(px, x2, _mm512_set1_pd(9.99999999999999999910e-1));
  px = _mm512_mul_pd(px, x);
  __m512d qx = _mm512_set1_pd(3.00198505138664455042e-6);
  qx = _mm512_fmadd_pd(qx, x2, _mm512_set1_pd(2.52448340349684104192e-3));
  qx = _mm512_fmadd_pd(qx, x2, _mm512_set1_pd(2.27265548208155028766e-1));
  qx = _mm512_fmadd_pd(qx, x2, _mm512_set1_pd(2.00000000000000000009e0));
  x = _mm512_div_pd(px, _mm512_sub_pd(qx, px));
  x = _mm512_fmadd_pd(_mm512_set1_pd(2.0), x, _mm512_set1_pd(1.0));
  return EigenMax(EigenLdexp(x, fx), x_in);
}

struct SigmoidOp {  // (1 + exp(-z))^-1; pnegate is 0 - z
  ASSISTOPT_AVX512 static __m512d Packet(__m512d z) {
    const __m512d one = _mm512_set1_pd(1.0);
    return _mm512_div_pd(one, _mm512_add_pd(one, EigenExp(_mm512_sub_pd(_mm512_setzero_pd(), z))));
  }
  static double Scalar(double z) { return 1.0 / (1.0 + std::exp(-z)); }
};
struct TanhOp {  // FastTanh: 1 - 2 / (exp(2 z) + 1)
  ASSISTOPT_AVX512 static __m512d Packet(__m512d z) {
    const __m512d one = _mm512_set1_pd(1.0), two = _mm512_set1_pd(2.0);
    return _mm512_sub_pd(one,
                         _mm512_div_pd(two, _mm512_add_pd(EigenExp(_mm512_mul_pd(two, z)), one)));
  }
  static double Scalar(double z) { return 1.0 - 2.0 / (std::exp(2.0 * z) + 1.0); }
};

ASSISTOPT_AVX512 inline __mmask8 Mask(Index n) {
  return n >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << n) - 1);
}

// dst[0, n) = Op(src[0, n)) as Eigen's linear traversal with 4-double packets runs it: the
// elements before the first 32-byte boundary of dst and after its last full packet by the
// scalar expression, the rest by the packet one (8 at a time here: each element is on its own).
template <typename Op>
ASSISTOPT_AVX512 void Apply(const double* src, double* dst, Index n) {
  const auto address = reinterpret_cast<std::uintptr_t>(dst);
  const Index start =
      std::min<Index>(static_cast<Index>((4 - (address / sizeof(double)) % 4) % 4), n);
  const Index end = start + (n - start) / 4 * 4;
  for (Index i = start; i < end; i += 8) {
    const __mmask8 mask = Mask(end - i);
    _mm512_mask_storeu_pd(dst + i, mask, Op::Packet(_mm512_maskz_loadu_pd(mask, src + i)));
  }
  for (Index i = 0; i < start; ++i) dst[i] = Op::Scalar(src[i]);
  for (Index i = end; i < n; ++i) dst[i] = Op::Scalar(src[i]);
}

// f * c_prev rounded on its own, then i g fused into the sum (how GCC contracted it here).
ASSISTOPT_AVX512 inline __m512d Product(__m512d a, __m512d b) {
  __m512d p = _mm512_mul_pd(a, b);
  asm("" : "+v"(p));
  return p;
}

ASSISTOPT_AVX512 void CellStepAvx512(Index h, double* a, const double* c_prev, double* cell,
                                     double* tanh_cell, double* hidden) {
  Apply<SigmoidOp>(a, a, 2 * h);
  Apply<TanhOp>(a + 2 * h, a + 2 * h, h);
  Apply<SigmoidOp>(a + 3 * h, a + 3 * h, h);
  for (Index k = 0; k < h; k += 8) {
    const __mmask8 m = Mask(h - k);
    const __m512d i = _mm512_maskz_loadu_pd(m, a + k), f = _mm512_maskz_loadu_pd(m, a + h + k);
    const __m512d g = _mm512_maskz_loadu_pd(m, a + 2 * h + k);
    _mm512_mask_storeu_pd(cell + k, m,
                          _mm512_fmadd_pd(i, g, Product(f, _mm512_maskz_loadu_pd(m, c_prev + k))));
  }
  Apply<TanhOp>(cell, tanh_cell, h);
  for (Index k = 0; k < h; k += 8) {
    const __mmask8 m = Mask(h - k);
    _mm512_mask_storeu_pd(hidden + k, m,
                          _mm512_mul_pd(_mm512_maskz_loadu_pd(m, a + 3 * h + k),
                                        _mm512_maskz_loadu_pd(m, tanh_cell + k)));
  }
}

#pragma GCC diagnostic pop
}  // namespace
#endif

bool Available() { return internal::EigenExactKernelsAvailable(); }

bool CellStep(int h, double* gates, const double* c_prev, double* cell, double* tanh_cell,
              double* hidden) {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  if (!Available() || h <= 0) return false;
  CellStepAvx512(h, gates, c_prev, cell, tanh_cell, hidden);
  return true;
#else
  (void)h, (void)gates, (void)c_prev, (void)cell, (void)tanh_cell, (void)hidden;
  return false;
#endif
}

}  // namespace assistopt::core::control_kernels
