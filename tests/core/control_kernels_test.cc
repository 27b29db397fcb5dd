#include "core/control_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/control_objective.h"
#include "tests/core/test_util.h"

namespace assistopt::core {
namespace {

bool SameBits(const double* a, const double* b, int n) {
  return std::memcmp(a, b, sizeof(double) * n) == 0;
}

// The double rollout with the cell step in the kernels and in Eigen's own code: the same bits
// in the value, the gradient and every prediction, over random states, controls, models (the
// toy and washing sizes, odd hidden sizes) and horizons. The kernel's exp split follows the
// caches' addresses, which differ between the two objectives and between horizon steps.
TEST(ControlKernels, TheRolloutIsBitIdenticalToEigensCode) {
  if (!control_kernels::Available()) GTEST_SKIP() << "no AVX-512 or another Eigen build";
  struct Case {
    int s_dim, u_dim, hidden, horizon;
  };
  const Case cases[] = {{4, 2, 39, 1}, {4, 2, 39, 5}, {24, 14, 39, 1}, {24, 14, 39, 3},
                        {3, 2, 7, 4},  {5, 3, 33, 2}, {3, 1, 1, 3}};
  Rng rng(31);
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "s " << c.s_dim << ", u " << c.u_dim << ", hidden "
                                      << c.hidden << ", H " << c.horizon);
    const Layout layout = testing::MakeLayout(c.s_dim - 2, 2, c.u_dim);
    const AutoregressiveModel model = testing::RandomModel(layout, c.hidden, 41);
    ControlObjectiveOptions exact, eigen;
    exact.horizon = eigen.horizon = c.horizon;
    eigen.exact_kernels = false;
    ControlObjective with(model, exact), without(model, eigen);
    ControlReferences refs = ControlReferences::None(layout);
    refs.s_mask.setConstant(true);
    refs.u_mask.setConstant(true);
    for (int trial = 0; trial < 40; ++trial) {
      LstmState state = model.InitialState();
      for (int j = 0; j < model.hidden(); ++j) {
        state.h[j] = std::tanh(rng.Normal());
        state.c[j] = 3.0 * rng.Normal();
      }
      Eigen::VectorXd s(layout.s_dim()), u(with.NumParameters());
      for (int i = 0; i < s.size(); ++i) s[i] = 2.0 * rng.Normal();
      for (int i = 0; i < u.size(); ++i) u[i] = 4.0 * rng.Normal();
      for (int i = 0; i < refs.s.size(); ++i) refs.s[i] = rng.Normal();
      for (int i = 0; i < refs.u.size(); ++i) refs.u[i] = rng.Normal();
      const double p_prev = rng.Uniform(0.0, 1.0);
      with.Reset(state, s, p_prev, refs);
      without.Reset(state, s, p_prev, refs);
      double cost_with = 0, cost_without = 0;
      Eigen::VectorXd grad_with(u.size()), grad_without(u.size());
      ASSERT_TRUE(with.Evaluate(u.data(), &cost_with, grad_with.data()));
      ASSERT_TRUE(without.Evaluate(u.data(), &cost_without, grad_without.data()));
      EXPECT_TRUE(SameBits(&cost_with, &cost_without, 1));
      EXPECT_TRUE(SameBits(grad_with.data(), grad_without.data(), static_cast<int>(u.size())));
      EXPECT_TRUE(SameBits(with.LastOutput().data(), without.LastOutput().data(), layout.dim()));
      const Eigen::VectorXd p_with = with.LastAssistance(), p_without = without.LastAssistance();
      EXPECT_TRUE(SameBits(p_with.data(), p_without.data(), c.horizon));
    }
  }
}

}  // namespace
}  // namespace assistopt::core
