#include "core/training_fast_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/float_kernels.h"
#include "core/random.h"

namespace assistopt::core::training_fast_math {
namespace {

std::vector<float> RandomValues(int n, Rng& rng, double scale = 1.0) {
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(scale * rng.Normal());
  return v;
}

float MaxAbsDifference(const std::vector<float>& a, const std::vector<float>& b) {
  float d = 0.0f;
  for (size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

double Sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

// A step's gate pre-activations (4H x B, spread like trained ones) and previous cell (H x B).
struct CellInputs {
  std::vector<float> pre, c_prev;
};
CellInputs RandomCellInputs(int h, int batch, uint64_t seed) {
  Rng rng(seed);
  CellInputs in;
  in.pre = RandomValues(4 * h * batch, rng, 3.0);
  in.c_prev = RandomValues(h * batch, rng);
  return in;
}

// Hidden 39 (the washing model: every masked tail), 7 and 16 (whole registers), batch 4.
class FastMathTest : public ::testing::TestWithParam<int> {};

TEST_P(FastMathTest, CellForwardIsTheLstmCellInDouble) {
  const int h = GetParam(), batch = 4, rows = 4 * h;
  const auto [pre, c_prev] = RandomCellInputs(h, batch, 3);
  std::vector<float> gates = pre, c(h * batch), tc(h * batch), hid(h * batch);
  CellForward(h, batch, gates.data(), c_prev.data(), c.data(), tc.data(), hid.data());
  for (int b = 0; b < batch; ++b) {
    for (int k = 0; k < h; ++k) {
      const double i = Sigmoid(pre[b * rows + k]), f = Sigmoid(pre[b * rows + h + k]);
      const double g = std::tanh(pre[b * rows + 2 * h + k]), o = Sigmoid(pre[b * rows + 3 * h + k]);
      const double cell = f * c_prev[b * h + k] + i * g;
      EXPECT_NEAR(gates[b * rows + k], i, 1e-6);
      EXPECT_NEAR(gates[b * rows + 2 * h + k], g, 1e-6);
      EXPECT_NEAR(c[b * h + k], cell, 1e-5);
      EXPECT_NEAR(hid[b * h + k], o * std::tanh(cell), 1e-5);
    }
  }
}

TEST_P(FastMathTest, EveryKernelGivesTheSameCellWithinFloatRounding) {
  const int h = GetParam(), batch = 4;
  const auto [pre, c_prev] = RandomCellInputs(h, batch, 4);
  std::vector<float> ref_g = pre, ref_c(h * batch), ref_tc(h * batch), ref_h(h * batch);
  CellForward(h, batch, ref_g.data(), c_prev.data(), ref_c.data(), ref_tc.data(), ref_h.data(),
              InferenceKernel::kEigen);
  for (const InferenceKernel k : {InferenceKernel::kAvx2, InferenceKernel::kAvx512}) {
    if (!CpuHas(k)) continue;
    std::vector<float> g = pre, c(h * batch), tc(h * batch), hid(h * batch);
    CellForward(h, batch, g.data(), c_prev.data(), c.data(), tc.data(), hid.data(), k);
    EXPECT_LT(MaxAbsDifference(g, ref_g), 1e-6) << ToString(k);
    EXPECT_LT(MaxAbsDifference(hid, ref_h), 1e-6) << ToString(k);
  }
}

TEST_P(FastMathTest, CellBackwardKernelsAgreeAndZeroTheForgetGateAtTheFirstStep) {
  const int h = GetParam(), batch = 4, rows = 4 * h;
  Rng rng(5);
  std::vector<float> gates = RandomValues(rows * batch, rng);
  for (float& a : gates) a = static_cast<float>(Sigmoid(a));
  const std::vector<float> c_prev = RandomValues(h * batch, rng);
  std::vector<float> tc = RandomValues(h * batch, rng);
  for (float& t : tc) t = std::tanh(t);
  const std::vector<float> d_hidden = RandomValues(h * batch, rng);
  const std::vector<float> d_h_next = RandomValues(h * batch, rng);
  const std::vector<float> d_c_next = RandomValues(h * batch, rng);
  for (const bool first_step : {false, true}) {
    const float* cp = first_step ? nullptr : c_prev.data();
    std::vector<float> ref_dh(h * batch), ref_dcn = d_c_next, ref_da(rows * batch, 7.0f);
    CellBackward(h, batch, gates.data(), cp, tc.data(), d_hidden.data(), d_h_next.data(),
                 ref_dh.data(), ref_dcn.data(), ref_da.data(), InferenceKernel::kEigen);
    // The algebra, written out once for one element of the last column.
    const int b = batch - 1, k = h - 1;
    const float* a = gates.data() + b * rows;
    const double dh = d_hidden[b * h + k] + d_h_next[b * h + k];
    const double t = tc[b * h + k];
    const double dc = dh * a[3 * h + k] * (1 - t * t) + d_c_next[b * h + k];
    EXPECT_NEAR(ref_da[b * rows + 3 * h + k], dh * t * a[3 * h + k] * (1 - a[3 * h + k]), 1e-6);
    EXPECT_NEAR(ref_da[b * rows + k], dc * a[2 * h + k] * a[k] * (1 - a[k]), 1e-6);
    EXPECT_NEAR(ref_da[b * rows + 2 * h + k], dc * a[k] * (1 - a[2 * h + k] * a[2 * h + k]), 1e-6);
    if (first_step) {
      for (int r = 0; r < batch; ++r)
        for (int j = 0; j < h; ++j) EXPECT_EQ(ref_da[r * rows + h + j], 0.0f);
    } else {
      EXPECT_NEAR(ref_da[b * rows + h + k], dc * c_prev[b * h + k] * a[h + k] * (1 - a[h + k]),
                  1e-6);
      EXPECT_NEAR(ref_dcn[b * h + k], dc * a[h + k], 1e-6);
    }
    if (!CpuHas(InferenceKernel::kAvx512)) continue;
    std::vector<float> dh_v(h * batch), dcn = d_c_next, da(rows * batch, 7.0f);
    CellBackward(h, batch, gates.data(), cp, tc.data(), d_hidden.data(), d_h_next.data(),
                 dh_v.data(), dcn.data(), da.data(), InferenceKernel::kAvx512);
    EXPECT_LT(MaxAbsDifference(dh_v, ref_dh), 1e-6);
    EXPECT_LT(MaxAbsDifference(dcn, ref_dcn), 1e-6);
    EXPECT_LT(MaxAbsDifference(da, ref_da), 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Hidden, FastMathTest, ::testing::Values(39, 7, 16));

TEST(FastMath, AdamUpdateIsAdamWithBiasCorrection) {
  const int n = 1000 + 7;  // a masked tail
  Rng rng(6);
  const std::vector<float> g = RandomValues(n, rng), m0 = RandomValues(n, rng, 0.1);
  std::vector<float> v0 = RandomValues(n, rng, 0.1);
  for (float& x : v0) x = x * x;
  const std::vector<float> w0 = RandomValues(n, rng);
  const float lr = 1e-3f, b1 = 0.9f, b2 = 0.999f, c1 = 0.5f, c2 = 0.1f, eps = 1e-8f;
  for (const InferenceKernel k : {InferenceKernel::kEigen, InferenceKernel::kAvx512}) {
    if (!CpuHas(k)) continue;
    std::vector<float> m = m0, v = v0, w = w0;
    AdamUpdate(n, lr, b1, b2, c1, c2, eps, g.data(), m.data(), v.data(), w.data(), k);
    for (int i = 0; i < n; ++i) {
      const double mi = b1 * m0[i] + (1 - b1) * g[i];
      const double vi = b2 * v0[i] + (1 - b2) * g[i] * static_cast<double>(g[i]);
      ASSERT_NEAR(m[i], mi, 1e-6) << ToString(k) << " " << i;
      ASSERT_NEAR(v[i], vi, 1e-6) << ToString(k) << " " << i;
      ASSERT_NEAR(w[i], w0[i] - lr * (mi / c1) / (std::sqrt(vi / c2) + eps), 1e-6)
          << ToString(k) << " " << i;
    }
  }
}

}  // namespace
}  // namespace assistopt::core::training_fast_math
