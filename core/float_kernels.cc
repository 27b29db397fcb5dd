#include "core/float_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define ASSISTOPT_X86_KERNELS 1
#else
#define ASSISTOPT_X86_KERNELS 0
#endif

namespace assistopt::core {
namespace {

constexpr int kBlock = 80;  // rows per register block: 10 AVX2 / 5 AVX-512 accumulators

// ---------------------------------------------------------------- portable (Eigen)
void TanhScalar(float* v, int n) {
  for (int k = 0; k < n; ++k)
    v[k] = 1.0f - 2.0f / (std::exp(std::clamp(2.0f * v[k], -40.0f, 40.0f)) + 1.0f);
}

#if ASSISTOPT_X86_KERNELS
// ---------------------------------------------------------------- AVX2 + FMA
// out[r0, r0 + 8 NB) += A x over those rows: NB accumulators in registers while the columns
// stream by (independent chains: one accumulator per block would be a chain of `cols`
// dependent FMAs, latency-bound; the head's 5 tail blocks cost 0.2 us that way). S > 1 splits
// the columns over S accumulator sets (column j into set j mod S), summed at the end.
template <int NB, int S>
__attribute__((target("avx2,fma"))) void BlockAvx2(const float* w, int cols, const float* x,
                                                   float* out, int r0) {
  __m256 acc[S][NB];
  for (int k = 0; k < NB; ++k) acc[0][k] = _mm256_loadu_ps(out + r0 + 8 * k);
  for (int s = 1; s < S; ++s)
    for (int k = 0; k < NB; ++k) acc[s][k] = _mm256_setzero_ps();
  const float* panel =
      w + static_cast<size_t>(r0) * cols;  // this block's rows, column after column
  int j = 0;
  for (; j + S <= cols; j += S) {
    for (int s = 0; s < S; ++s) {
      const __m256 xj = _mm256_set1_ps(x[j + s]);
      const float* col = panel + static_cast<size_t>(j + s) * 8 * NB;
      for (int k = 0; k < NB; ++k)
        acc[s][k] = _mm256_fmadd_ps(_mm256_loadu_ps(col + 8 * k), xj, acc[s][k]);
    }
  }
  for (; j < cols; ++j) {
    const __m256 xj = _mm256_set1_ps(x[j]);
    const float* col = panel + static_cast<size_t>(j) * 8 * NB;
    for (int k = 0; k < NB; ++k)
      acc[0][k] = _mm256_fmadd_ps(_mm256_loadu_ps(col + 8 * k), xj, acc[0][k]);
  }
  for (int s = 1; s < S; ++s)
    for (int k = 0; k < NB; ++k) acc[0][k] = _mm256_add_ps(acc[0][k], acc[s][k]);
  for (int k = 0; k < NB; ++k) _mm256_storeu_ps(out + r0 + 8 * k, acc[0][k]);
}

// out += A x, A in panels (PanelLayout), rows a multiple of 8.
__attribute__((target("avx2,fma"))) void ProductAvx2(const float* w, int rows, int cols,
                                                     const float* x, float* out) {
  int r0 = 0;
  for (; r0 + kBlock <= rows; r0 += kBlock) BlockAvx2<10, 1>(w, cols, x, out, r0);
  switch ((rows - r0) / 8) {  // the rest in one pass
    case 9:
      BlockAvx2<9, 1>(w, cols, x, out, r0);
      break;
    case 8:
      BlockAvx2<8, 1>(w, cols, x, out, r0);
      break;
    case 7:
      BlockAvx2<7, 1>(w, cols, x, out, r0);
      break;
    case 6:
      BlockAvx2<6, 1>(w, cols, x, out, r0);
      break;
    case 5:
      BlockAvx2<5, 1>(w, cols, x, out, r0);
      break;
    case 4:
      BlockAvx2<4, 1>(w, cols, x, out, r0);
      break;
    case 3:
      BlockAvx2<3, 2>(w, cols, x, out, r0);
      break;
    case 2:
      BlockAvx2<2, 4>(w, cols, x, out, r0);
      break;
    case 1:
      BlockAvx2<1, 4>(w, cols, x, out, r0);
      break;
    default:
      break;
  }
}

// exp by Cody-Waite range reduction and the Cephes degree-5 polynomial (rel. error ~1e-7).
__attribute__((target("avx2,fma"))) inline __m256 ExpAvx2(__m256 x) {
  const __m256 n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)),
                                   _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r);
  __m256 p = _mm256_set1_ps(1.9875691500e-4f);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.3981999507e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(8.3334519073e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(4.1665795894e-2f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.6666665459e-1f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(5.0000001201e-1f));
  p = _mm256_fmadd_ps(p, _mm256_mul_ps(r, r), _mm256_add_ps(r, _mm256_set1_ps(1.0f)));
  // 2^n into the exponent field (n in [-58, 58] after the caller's clamp).
  const __m256i e =
      _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(p, _mm256_castsi256_ps(e));
}

__attribute__((target("avx2,fma"))) void TanhAvx2(float* v, int n) {
  const __m256 one = _mm256_set1_ps(1.0f), two = _mm256_set1_ps(2.0f);
  const __m256 lo = _mm256_set1_ps(-40.0f), hi = _mm256_set1_ps(40.0f);
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256 z =
        _mm256_min_ps(hi, _mm256_max_ps(lo, _mm256_mul_ps(two, _mm256_loadu_ps(v + k))));
    const __m256 d = _mm256_add_ps(ExpAvx2(z), one);
    __m256 r = _mm256_rcp_ps(d);
    r = _mm256_mul_ps(r, _mm256_fnmadd_ps(d, r, two));  // one Newton step: r (2 - d r)
    _mm256_storeu_ps(v + k, _mm256_fnmadd_ps(two, r, one));
  }
  TanhScalar(v + k, n - k);
}

// ---------------------------------------------------------------- AVX-512
// GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h (the masked
// intrinsics' _mm512_undefined_ps()): a false positive, silenced for these functions only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// As BlockAvx2, 16 rows per register.
template <int NB, int S>
__attribute__((target("avx512f"))) void BlockAvx512(const float* w, int cols, const float* x,
                                                    float* out, int r0) {
  __m512 acc[S][NB];
  for (int k = 0; k < NB; ++k) acc[0][k] = _mm512_loadu_ps(out + r0 + 16 * k);
  for (int s = 1; s < S; ++s)
    for (int k = 0; k < NB; ++k) acc[s][k] = _mm512_setzero_ps();
  const float* panel = w + static_cast<size_t>(r0) * cols;
  int j = 0;
  for (; j + S <= cols; j += S) {
    for (int s = 0; s < S; ++s) {
      const __m512 xj = _mm512_set1_ps(x[j + s]);
      const float* col = panel + static_cast<size_t>(j + s) * 16 * NB;
      for (int k = 0; k < NB; ++k)
        acc[s][k] = _mm512_fmadd_ps(_mm512_loadu_ps(col + 16 * k), xj, acc[s][k]);
    }
  }
  for (; j < cols; ++j) {
    const __m512 xj = _mm512_set1_ps(x[j]);
    const float* col = panel + static_cast<size_t>(j) * 16 * NB;
    for (int k = 0; k < NB; ++k)
      acc[0][k] = _mm512_fmadd_ps(_mm512_loadu_ps(col + 16 * k), xj, acc[0][k]);
  }
  for (int s = 1; s < S; ++s)
    for (int k = 0; k < NB; ++k) acc[0][k] = _mm512_add_ps(acc[0][k], acc[s][k]);
  for (int k = 0; k < NB; ++k) _mm512_storeu_ps(out + r0 + 16 * k, acc[0][k]);
}

// out += A x, A in panels (PanelLayout), rows a multiple of 16.
__attribute__((target("avx512f"))) void ProductAvx512(const float* w, int rows, int cols,
                                                      const float* x, float* out) {
  int r0 = 0;
  for (; r0 + kBlock <= rows; r0 += kBlock) BlockAvx512<5, 1>(w, cols, x, out, r0);
  switch ((rows - r0) / 16) {
    case 4:
      BlockAvx512<4, 1>(w, cols, x, out, r0);
      break;
    case 3:
      BlockAvx512<3, 2>(w, cols, x, out, r0);
      break;
    case 2:
      BlockAvx512<2, 4>(w, cols, x, out, r0);
      break;
    case 1:
      BlockAvx512<1, 4>(w, cols, x, out, r0);
      break;
    default:
      break;
  }
}

__attribute__((target("avx512f"))) inline __m512 ExpAvx512(__m512 x) {
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r);
  __m512 p = _mm512_set1_ps(1.9875691500e-4f);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.3981999507e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(8.3334519073e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(4.1665795894e-2f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.6666665459e-1f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(5.0000001201e-1f));
  p = _mm512_fmadd_ps(p, _mm512_mul_ps(r, r), _mm512_add_ps(r, _mm512_set1_ps(1.0f)));
  return _mm512_scalef_ps(p, n);  // p * 2^n
}

__attribute__((target("avx512f"))) void TanhAvx512(float* v, int n) {
  const __m512 one = _mm512_set1_ps(1.0f), two = _mm512_set1_ps(2.0f);
  const __m512 lo = _mm512_set1_ps(-40.0f), hi = _mm512_set1_ps(40.0f);
  for (int k = 0; k < n; k += 16) {
    // The last 1..16 values under a mask (a scalar tail cost as much as the vectors).
    const __mmask16 m = n - k >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << (n - k)) - 1);
    const __m512 z =
        _mm512_min_ps(hi, _mm512_max_ps(lo, _mm512_mul_ps(two, _mm512_maskz_loadu_ps(m, v + k))));
    const __m512 d = _mm512_add_ps(ExpAvx512(z), one);
    __m512 r = _mm512_rcp14_ps(d);
    r = _mm512_mul_ps(r, _mm512_fnmadd_ps(d, r, two));
    _mm512_mask_storeu_ps(v + k, m, _mm512_fnmadd_ps(two, r, one));
  }
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ASSISTOPT_X86_KERNELS

}  // namespace

#if ASSISTOPT_X86_KERNELS
bool CpuHas(InferenceKernel k) {
  __builtin_cpu_init();
  if (k == InferenceKernel::kAvx512) return __builtin_cpu_supports("avx512f");
  if (k == InferenceKernel::kAvx2)
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return k == InferenceKernel::kEigen;
}
#else
bool CpuHas(InferenceKernel k) { return k == InferenceKernel::kEigen; }
#endif

const char* ToString(InferenceKernel kernel) {
  switch (kernel) {
    case InferenceKernel::kAuto:
      return "auto";
    case InferenceKernel::kEigen:
      return "eigen";
    case InferenceKernel::kAvx2:
      return "avx2";
    case InferenceKernel::kAvx512:
      return "avx512";
  }
  return "?";
}

InferenceKernel ResolveKernel(InferenceKernel kernel, const char* who) {
  if (kernel == InferenceKernel::kAuto) {
    for (InferenceKernel k :
         {InferenceKernel::kAvx512, InferenceKernel::kAvx2, InferenceKernel::kEigen})
      if (CpuHas(k)) return k;
  }
  if (!CpuHas(kernel))
    throw std::invalid_argument(std::string(who) + ": the " + ToString(kernel) +
                                " kernel is not available on this build or CPU");
  return kernel;
}

void FloatPanel::Assign(const Eigen::MatrixXf& unpadded, InferenceKernel kernel) {
  rows_ = PaddedRows(static_cast<int>(unpadded.rows()));
  cols_ = static_cast<int>(unpadded.cols());
  Eigen::MatrixXf m = Eigen::MatrixXf::Zero(rows_, cols_);
  m.topRows(unpadded.rows()) = unpadded;
  const size_t bytes =
      std::max<size_t>(64, (static_cast<size_t>(rows_) * cols_ * sizeof(float) + 63) / 64 * 64);
  float* p = static_cast<float*>(std::aligned_alloc(64, bytes));
  if (!p) throw std::bad_alloc();
  data_ = {p, [](float* q) { std::free(q); }};
  if (kernel == InferenceKernel::kEigen) {
    std::copy(m.data(), m.data() + m.size(), p);
    return;
  }
  // Panels of kBlock rows (the last one: the rest), each stored column after column, so a
  // register block reads one contiguous stream instead of a stride of 4 rows bytes.
  for (int r0 = 0; r0 < rows_; r0 += kBlock) {
    const int n = std::min(kBlock, rows_ - r0);
    float* panel = p + static_cast<size_t>(r0) * cols_;
    for (int j = 0; j < cols_; ++j)
      for (int r = 0; r < n; ++r) panel[static_cast<size_t>(j) * n + r] = m(r0 + r, j);
  }
}

void Product(InferenceKernel kernel, const FloatPanel& a, const float* x, float* out) {
#if ASSISTOPT_X86_KERNELS
  if (kernel == InferenceKernel::kAvx512)
    return ProductAvx512(a.data(), a.rows(), a.cols(), x, out);
  if (kernel == InferenceKernel::kAvx2) return ProductAvx2(a.data(), a.rows(), a.cols(), x, out);
#endif
  (void)kernel;
  Eigen::Map<Eigen::VectorXf>(out, a.rows()).noalias() +=
      Eigen::Map<const Eigen::MatrixXf>(a.data(), a.rows(), a.cols()) *
      Eigen::Map<const Eigen::VectorXf>(x, a.cols());
}

void Tanh(InferenceKernel kernel, float* v, int n) {
#if ASSISTOPT_X86_KERNELS
  if (kernel == InferenceKernel::kAvx512) return TanhAvx512(v, n);
  if (kernel == InferenceKernel::kAvx2) return TanhAvx2(v, n);
#endif
  (void)kernel;
  TanhScalar(v, n);
}

}  // namespace assistopt::core
