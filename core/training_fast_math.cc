#include "core/training_fast_math.h"

#include <cmath>

#include "core/float_kernels.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define ASSISTOPT_X86_KERNELS 1
#else
#define ASSISTOPT_X86_KERNELS 0
#endif

namespace assistopt::core::training_fast_math {
namespace {

// kAuto -> the fastest kernel this CPU has, resolved once.
InferenceKernel Resolve(InferenceKernel kernel) {
  static const InferenceKernel fastest = ResolveKernel(InferenceKernel::kAuto, "training");
  return kernel == InferenceKernel::kAuto ? fastest : ResolveKernel(kernel, "training");
}

#if ASSISTOPT_X86_KERNELS
// GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h (the masked
// intrinsics' _mm512_undefined_ps()): a false positive, silenced for these functions only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// CellBackward's column loop, 16 lanes at a time, the last 1..16 under a mask (GCC leaves the
// plain loop scalar: 13 streams).
__attribute__((target("avx512f"))) void ColumnBackwardAvx512(int h, const float* i, const float* cp,
                                                             const float* tc, const float* dhid,
                                                             const float* dhn, float* dh,
                                                             float* dcn, float* da) {
  const __m512 one = _mm512_set1_ps(1.0f);
  for (int k = 0; k < h; k += 16) {
    const __mmask16 m = h - k >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << (h - k)) - 1);
    const __m512 vi = _mm512_maskz_loadu_ps(m, i + k);
    const __m512 vf = _mm512_maskz_loadu_ps(m, i + h + k);
    const __m512 vg = _mm512_maskz_loadu_ps(m, i + 2 * h + k);
    const __m512 vo = _mm512_maskz_loadu_ps(m, i + 3 * h + k);
    const __m512 vtc = _mm512_maskz_loadu_ps(m, tc + k);
    const __m512 vdh =
        _mm512_add_ps(_mm512_maskz_loadu_ps(m, dhid + k), _mm512_maskz_loadu_ps(m, dhn + k));
    _mm512_mask_storeu_ps(dh + k, m, vdh);
    // d_c = d_h o (1 - tc^2) + d_c_next
    const __m512 vdc = _mm512_fmadd_ps(_mm512_mul_ps(vdh, vo), _mm512_fnmadd_ps(vtc, vtc, one),
                                       _mm512_maskz_loadu_ps(m, dcn + k));
    const __m512 d_o =
        _mm512_mul_ps(_mm512_mul_ps(vdh, vtc), _mm512_mul_ps(vo, _mm512_sub_ps(one, vo)));
    const __m512 d_i =
        _mm512_mul_ps(_mm512_mul_ps(vdc, vg), _mm512_mul_ps(vi, _mm512_sub_ps(one, vi)));
    const __m512 d_g = _mm512_mul_ps(_mm512_mul_ps(vdc, vi), _mm512_fnmadd_ps(vg, vg, one));
    _mm512_mask_storeu_ps(da + k, m, d_i);
    _mm512_mask_storeu_ps(da + 2 * h + k, m, d_g);
    _mm512_mask_storeu_ps(da + 3 * h + k, m, d_o);
    if (cp) {
      const __m512 d_f = _mm512_mul_ps(_mm512_mul_ps(vdc, _mm512_maskz_loadu_ps(m, cp + k)),
                                       _mm512_mul_ps(vf, _mm512_sub_ps(one, vf)));
      _mm512_mask_storeu_ps(da + h + k, m, d_f);
      _mm512_mask_storeu_ps(dcn + k, m, _mm512_mul_ps(vdc, vf));
    } else {
      _mm512_mask_storeu_ps(da + h + k, m, _mm512_setzero_ps());
    }
  }
}
__attribute__((target("avx512f"))) void AdamAvx512(int n, float lr, float b1, float b2, float c1,
                                                   float c2, float eps, const float* g, float* m,
                                                   float* v, float* w) {
  const __m512 vb1 = _mm512_set1_ps(b1), vb2 = _mm512_set1_ps(b2);
  const __m512 va1 = _mm512_set1_ps(1.0f - b1), va2 = _mm512_set1_ps(1.0f - b2);
  const __m512 step = _mm512_set1_ps(lr / c1), inv_c2 = _mm512_set1_ps(1.0f / c2);
  const __m512 veps = _mm512_set1_ps(eps);
  for (int k = 0; k < n; k += 16) {
    const __mmask16 mk = n - k >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << (n - k)) - 1);
    const __m512 vg = _mm512_maskz_loadu_ps(mk, g + k);
    const __m512 vm =
        _mm512_fmadd_ps(vb1, _mm512_maskz_loadu_ps(mk, m + k), _mm512_mul_ps(va1, vg));
    const __m512 vv = _mm512_fmadd_ps(vb2, _mm512_maskz_loadu_ps(mk, v + k),
                                      _mm512_mul_ps(va2, _mm512_mul_ps(vg, vg)));
    _mm512_mask_storeu_ps(m + k, mk, vm);
    _mm512_mask_storeu_ps(v + k, mk, vv);
    const __m512 den = _mm512_add_ps(_mm512_sqrt_ps(_mm512_mul_ps(vv, inv_c2)), veps);
    const __m512 vw = _mm512_maskz_loadu_ps(mk, w + k);
    _mm512_mask_storeu_ps(w + k, mk,
                          _mm512_sub_ps(vw, _mm512_div_ps(_mm512_mul_ps(step, vm), den)));
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ASSISTOPT_X86_KERNELS

}  // namespace

void CellForward(int hidden, int batch, float* gates, const float* c_prev, float* c, float* tanh_c,
                 float* h_out, InferenceKernel kernel) {
  kernel = Resolve(kernel);
  const int h = hidden, rows = 4 * hidden;
  // sigma(z) = (1 + tanh(z / 2)) / 2: halve the i, f and o rows, then one tanh pass over
  // every gate of every column.
  for (int b = 0; b < batch; ++b) {
    float* a = gates + b * rows;
    for (int k = 0; k < 2 * h; ++k) a[k] *= 0.5f;
    for (int k = 3 * h; k < rows; ++k) a[k] *= 0.5f;
  }
  Tanh(kernel, gates, rows * batch);
  for (int b = 0; b < batch; ++b) {
    float* a = gates + b * rows;
    for (int k = 0; k < 2 * h; ++k) a[k] = 0.5f * a[k] + 0.5f;
    for (int k = 3 * h; k < rows; ++k) a[k] = 0.5f * a[k] + 0.5f;
    const float* i = a;
    const float* f = a + h;
    const float* g = a + 2 * h;
    float* cb = c + b * h;
    if (c_prev) {
      const float* cp = c_prev + b * h;
      for (int k = 0; k < h; ++k) cb[k] = f[k] * cp[k] + i[k] * g[k];
    } else {
      for (int k = 0; k < h; ++k) cb[k] = i[k] * g[k];
    }
  }
  for (int k = 0; k < h * batch; ++k) tanh_c[k] = c[k];
  Tanh(kernel, tanh_c, h * batch);
  for (int b = 0; b < batch; ++b) {
    const float* o = gates + b * rows + 3 * h;
    const float* tc = tanh_c + b * h;
    float* hb = h_out + b * h;
    for (int k = 0; k < h; ++k) hb[k] = o[k] * tc[k];
  }
}

void CellBackward(int hidden, int batch, const float* gates, const float* c_prev,
                  const float* tanh_c, const float* d_hidden, const float* d_h_next, float* d_h,
                  float* d_c_next, float* d_gates, InferenceKernel kernel) {
  const int h = hidden, rows = 4 * hidden;
#if ASSISTOPT_X86_KERNELS
  if (Resolve(kernel) == InferenceKernel::kAvx512) {
    for (int b = 0; b < batch; ++b) {
      ColumnBackwardAvx512(h, gates + b * rows, c_prev ? c_prev + b * h : nullptr, tanh_c + b * h,
                           d_hidden + b * h, d_h_next + b * h, d_h + b * h, d_c_next + b * h,
                           d_gates + b * rows);
    }
    return;
  }
#endif
  // The portable loop (GCC leaves it scalar; the AVX-512 kernel above is the fast one).
  for (int b = 0; b < batch; ++b) {
    const float* i = gates + b * rows;
    const float* f = i + h;
    const float* g = i + 2 * h;
    const float* o = i + 3 * h;
    const float* tc = tanh_c + b * h;
    const float* cp = c_prev ? c_prev + b * h : nullptr;
    float* da = d_gates + b * rows;
    for (int k = 0; k < h; ++k) {
      const float dh = d_hidden[b * h + k] + d_h_next[b * h + k];
      d_h[b * h + k] = dh;
      const float dc = dh * o[k] * (1.0f - tc[k] * tc[k]) + d_c_next[b * h + k];
      da[3 * h + k] = dh * tc[k] * o[k] * (1.0f - o[k]);
      da[k] = dc * g[k] * i[k] * (1.0f - i[k]);
      da[2 * h + k] = dc * i[k] * (1.0f - g[k] * g[k]);
      if (cp) {
        da[h + k] = dc * cp[k] * f[k] * (1.0f - f[k]);
        d_c_next[b * h + k] = dc * f[k];
      } else {
        da[h + k] = 0.0f;  // c_0 = 0: the forget gate has no effect at t = 0
      }
    }
  }
}

void AdamUpdate(int n, float lr, float b1, float b2, float c1, float c2, float eps,
                const float* __restrict g, float* __restrict m, float* __restrict v,
                float* __restrict w, InferenceKernel kernel) {
#if ASSISTOPT_X86_KERNELS
  if (Resolve(kernel) == InferenceKernel::kAvx512) {
    return AdamAvx512(n, lr, b1, b2, c1, c2, eps, g, m, v, w);
  }
#endif
  const float a1 = 1.0f - b1, a2 = 1.0f - b2, inv_c1 = 1.0f / c1, inv_c2 = 1.0f / c2;
  for (int k = 0; k < n; ++k) {
    const float mk = b1 * m[k] + a1 * g[k];
    const float vk = b2 * v[k] + a2 * g[k] * g[k];
    m[k] = mk;
    v[k] = vk;
    w[k] -= lr * (mk * inv_c1) / (std::sqrt(vk * inv_c2) + eps);
  }
}

}  // namespace assistopt::core::training_fast_math
