#include "core/inference_lstm.h"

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
// dependent FMAs, latency-bound; the head's 5 tail blocks cost 0.2 us that way).
template <int NB>
__attribute__((target("avx2,fma"))) void BlockAvx2(const float* w, int cols, const float* x,
                                                   float* out, int r0) {
  __m256 acc[NB];
  for (int k = 0; k < NB; ++k) acc[k] = _mm256_loadu_ps(out + r0 + 8 * k);
  const float* panel =
      w + static_cast<size_t>(r0) * cols;  // this block's rows, column after column
  for (int j = 0; j < cols; ++j) {
    const __m256 xj = _mm256_set1_ps(x[j]);
    const float* col = panel + static_cast<size_t>(j) * 8 * NB;
    for (int k = 0; k < NB; ++k) acc[k] = _mm256_fmadd_ps(_mm256_loadu_ps(col + 8 * k), xj, acc[k]);
  }
  for (int k = 0; k < NB; ++k) _mm256_storeu_ps(out + r0 + 8 * k, acc[k]);
}

// out += A x, A in panels (PanelLayout), rows a multiple of 8.
__attribute__((target("avx2,fma"))) void ProductAvx2(const float* w, int rows, int cols,
                                                     const float* x, float* out) {
  int r0 = 0;
  for (; r0 + kBlock <= rows; r0 += kBlock) BlockAvx2<10>(w, cols, x, out, r0);
  switch ((rows - r0) / 8) {  // the rest in one pass
    case 9:
      BlockAvx2<9>(w, cols, x, out, r0);
      break;
    case 8:
      BlockAvx2<8>(w, cols, x, out, r0);
      break;
    case 7:
      BlockAvx2<7>(w, cols, x, out, r0);
      break;
    case 6:
      BlockAvx2<6>(w, cols, x, out, r0);
      break;
    case 5:
      BlockAvx2<5>(w, cols, x, out, r0);
      break;
    case 4:
      BlockAvx2<4>(w, cols, x, out, r0);
      break;
    case 3:
      BlockAvx2<3>(w, cols, x, out, r0);
      break;
    case 2:
      BlockAvx2<2>(w, cols, x, out, r0);
      break;
    case 1:
      BlockAvx2<1>(w, cols, x, out, r0);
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
template <int NB>
__attribute__((target("avx512f"))) void BlockAvx512(const float* w, int cols, const float* x,
                                                    float* out, int r0) {
  __m512 acc[NB];
  for (int k = 0; k < NB; ++k) acc[k] = _mm512_loadu_ps(out + r0 + 16 * k);
  const float* panel = w + static_cast<size_t>(r0) * cols;
  for (int j = 0; j < cols; ++j) {
    const __m512 xj = _mm512_set1_ps(x[j]);
    const float* col = panel + static_cast<size_t>(j) * 16 * NB;
    for (int k = 0; k < NB; ++k)
      acc[k] = _mm512_fmadd_ps(_mm512_loadu_ps(col + 16 * k), xj, acc[k]);
  }
  for (int k = 0; k < NB; ++k) _mm512_storeu_ps(out + r0 + 16 * k, acc[k]);
}

// out += A x, A in panels (PanelLayout), rows a multiple of 16.
__attribute__((target("avx512f"))) void ProductAvx512(const float* w, int rows, int cols,
                                                      const float* x, float* out) {
  int r0 = 0;
  for (; r0 + kBlock <= rows; r0 += kBlock) BlockAvx512<5>(w, cols, x, out, r0);
  switch ((rows - r0) / 16) {
    case 4:
      BlockAvx512<4>(w, cols, x, out, r0);
      break;
    case 3:
      BlockAvx512<3>(w, cols, x, out, r0);
      break;
    case 2:
      BlockAvx512<2>(w, cols, x, out, r0);
      break;
    case 1:
      BlockAvx512<1>(w, cols, x, out, r0);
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

// out += A x with the kernel (A: rows x cols in the block's layout).
void Product(InferenceKernel kernel, const float* a, int rows, int cols, const Eigen::VectorXf& x,
             Eigen::VectorXf* out) {
#if ASSISTOPT_X86_KERNELS
  if (kernel == InferenceKernel::kAvx512)
    return ProductAvx512(a, rows, cols, x.data(), out->data());
  if (kernel == InferenceKernel::kAvx2) return ProductAvx2(a, rows, cols, x.data(), out->data());
#endif
  (void)kernel;
  out->noalias() += Eigen::Map<const Eigen::MatrixXf>(a, rows, cols) * x;  // column-major
}

void Tanh(InferenceKernel kernel, float* v, int n) {
#if ASSISTOPT_X86_KERNELS
  if (kernel == InferenceKernel::kAvx512) return TanhAvx512(v, n);
  if (kernel == InferenceKernel::kAvx2) return TanhAvx2(v, n);
#endif
  (void)kernel;
  TanhScalar(v, n);
}

}  // namespace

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

std::vector<InferenceKernel> InferenceLstm::AvailableKernels() {
  std::vector<InferenceKernel> out;
  for (InferenceKernel k :
       {InferenceKernel::kAvx512, InferenceKernel::kAvx2, InferenceKernel::kEigen})
    if (CpuHas(k)) out.push_back(k);
  return out;
}

void InferenceLstm::Block::Assign(const Eigen::MatrixXf& m, bool panels) {
  rows = static_cast<int>(m.rows());
  cols = static_cast<int>(m.cols());
  const size_t bytes =
      std::max<size_t>(64, (static_cast<size_t>(rows) * cols * sizeof(float) + 63) / 64 * 64);
  float* p = static_cast<float*>(std::aligned_alloc(64, bytes));
  if (!p) throw std::bad_alloc();
  data = {p, [](float* q) { std::free(q); }};
  if (!panels) {
    std::copy(m.data(), m.data() + m.size(), p);
    return;
  }
  // Panels of kBlock rows (the last one: the rest), each stored column after column, so a
  // register block reads one contiguous stream instead of a 4 (I + H)-byte stride.
  for (int r0 = 0; r0 < rows; r0 += kBlock) {
    const int n = std::min(kBlock, rows - r0);
    float* panel = p + static_cast<size_t>(r0) * cols;
    for (int j = 0; j < cols; ++j)
      for (int r = 0; r < n; ++r) panel[static_cast<size_t>(j) * n + r] = m(r0 + r, j);
  }
}

InferenceLstm::InferenceLstm(const LstmWeights& weights, InferenceKernel kernel)
    : shape_(weights.shape()) {
  kernel_ = kernel == InferenceKernel::kAuto ? AvailableKernels().front() : kernel;
  if (!CpuHas(kernel_))
    throw std::invalid_argument(std::string("InferenceLstm: the ") + ToString(kernel_) +
                                " kernel is not available on this build or CPU");
  const int h = shape_.hidden, in = shape_.input;
  rows_ = (4 * h + 15) / 16 * 16;
  Eigen::MatrixXf wu = Eigen::MatrixXf::Zero(rows_, in + h);
  bias_ = Eigen::VectorXf::Zero(rows_);
  wu.topLeftCorner(4 * h, in) = weights.W().cast<float>();
  wu.block(0, in, 4 * h, h) = weights.U().cast<float>();
  bias_.head(4 * h) = weights.b().cast<float>();
  // sigma(z) = (1 + tanh(z / 2)) / 2: the i, f and o rows are halved so one tanh pass
  // serves every gate (the g rows, 2h..3h, are tanh already).
  for (int r = 0; r < 4 * h; ++r) {
    if (r >= 2 * h && r < 3 * h) continue;
    wu.row(r) *= 0.5f;
    bias_[r] *= 0.5f;
  }
  const bool panels = kernel_ != InferenceKernel::kEigen;
  wu_.Assign(wu, panels);
  const int out_rows = (shape_.output + 15) / 16 * 16;
  Eigen::MatrixXf head = Eigen::MatrixXf::Zero(out_rows, h);
  head.topRows(shape_.output) = weights.V().cast<float>();
  head_.Assign(head, panels);
  head_bias_ = Eigen::VectorXf::Zero(out_rows);
  head_bias_.head(shape_.output) = weights.d().cast<float>();
  xh_.resize(in + h);
  a_.resize(rows_);
  c_.resize(h);
  h_.resize(h);
  y_.resize(out_rows);
  scratch_ = InitialState();
  xf_.resize(in);
  yf_.resize(shape_.output);
}

FloatLstmState InferenceLstm::InitialState() const {
  return {Eigen::VectorXf::Zero(shape_.hidden), Eigen::VectorXf::Zero(shape_.hidden)};
}

void InferenceLstm::Step(const FloatLstmState& in, const Eigen::VectorXf& x, FloatLstmState* out,
                         Eigen::VectorXf* y) const {
  const int h = shape_.hidden, n_in = shape_.input;
  xh_.head(n_in) = x;
  xh_.tail(h) = in.h;
  a_ = bias_;
  Product(kernel_, wu_.data.get(), wu_.rows, wu_.cols, xh_, &a_);
  Tanh(kernel_, a_.data(), 4 * h);  // every gate in one pass
  const auto t = a_.head(4 * h).array();
  const auto i = 0.5f * (1.0f + t.segment(0, h));
  const auto f = 0.5f * (1.0f + t.segment(h, h));
  const auto g = t.segment(2 * h, h);
  const auto o = 0.5f * (1.0f + t.segment(3 * h, h));
  c_.array() = f * in.c.array() + i * g;
  h_ = c_;
  Tanh(kernel_, h_.data(), h);
  h_.array() *= o;
  out->c = c_;
  out->h = h_;
  if (y) {
    y_ = head_bias_;
    Product(kernel_, head_.data.get(), head_.rows, head_.cols, h_, &y_);
    *y = y_.head(shape_.output);
  }
}

void InferenceLstm::Step(const LstmState& in, const Eigen::VectorXd& x, LstmState* out,
                         Eigen::VectorXd* y) const {
  scratch_.h = in.h.cast<float>();
  scratch_.c = in.c.cast<float>();
  xf_ = x.cast<float>();
  Step(scratch_, xf_, &scratch_, &yf_);
  out->h = scratch_.h.cast<double>();
  out->c = scratch_.c.cast<double>();
  if (y) *y = yf_.cast<double>();
}

}  // namespace assistopt::core
