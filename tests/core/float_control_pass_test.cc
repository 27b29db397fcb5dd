// The control objective's float pass follows the double LSTM step forward and its own
// derivative backward, on every kernel this machine can run, for layouts whose gate, head
// and control blocks exercise full register blocks, tails and padding.
#include "core/float_control_pass.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/inference_lstm.h"
#include "core/random.h"

namespace assistopt::core {
namespace {

// Weights of a trained model's scale (as the inference test): gates saturate, cells grow.
LstmWeights Weights(const LstmShape& shape, uint64_t seed) {
  Rng rng(seed);
  LstmWeights w(shape);
  w.InitializeUniform(rng);
  w.flat() *= 3.0;
  return w;
}

Layout Odd(int s_robot, int s_obj, int u) {
  auto names = [](const std::string& stem, int n) {
    std::vector<std::string> v;
    for (int i = 0; i < n; ++i) v.push_back(stem + std::to_string(i));
    return v;
  };
  return Layout(names("r", s_robot), names("o", s_obj), names("u", u));
}

struct Case {
  const char* name;
  Layout layout;
  int hidden;
};

std::vector<Case> Cases() {
  return {{"washing", Layout::Washing(), 39},  // 160 gate rows, 14 controls
          {"toy", Layout::Toy2d(), 39},
          {"tiny", Odd(1, 1, 3), 3},      // 12 gate rows: padding only
          {"mixed", Odd(2, 3, 17), 21}};  // 96 gate rows, 17 controls: two blocks of W_u^T
}

// The double step's output at (s_n, u_n, p) from `state`.
Eigen::VectorXd DoubleOutput(const LstmWeights& w, const Layout& layout, const Eigen::VectorXd& s_n,
                             const Eigen::VectorXd& u_n, double p, const LstmState& state) {
  Eigen::VectorXd x(layout.dim()), y;
  x.head(layout.s_dim()) = s_n;
  x.segment(layout.u().begin, layout.u_dim()) = u_n;
  x[layout.p_index()] = p;
  LstmState next;
  LstmStep(w, x, state, &next, &y);
  return y;
}

TEST(FloatControlPass, FollowsTheDoubleStepAndItsDerivativeOnEveryKernel) {
  for (const Case& c : Cases()) {
    const Layout& layout = c.layout;
    const int dim = layout.dim();
    const LstmWeights w = Weights({dim, c.hidden, dim}, 5 + c.hidden);
    Rng rng(17);
    Eigen::VectorXd s_n(layout.s_dim()), u_n(layout.u_dim()), dy(dim);
    LstmState state = LstmState::Zero(c.hidden);
    for (InferenceKernel kernel : InferenceLstm::AvailableKernels()) {
      FloatControlPass pass(w, layout, kernel);
      EXPECT_EQ(pass.kernel(), kernel);
      for (int trial = 0; trial < 10; ++trial) {
        for (int i = 0; i < s_n.size(); ++i) s_n[i] = 1.5 * rng.Normal();
        for (int i = 0; i < u_n.size(); ++i) u_n[i] = 1.5 * rng.Normal();
        for (int i = 0; i < dim; ++i) dy[i] = rng.Normal();
        for (int i = 0; i < c.hidden; ++i) {
          state.h[i] = std::tanh(rng.Normal());
          state.c[i] = 2.0 * rng.Normal();
        }
        const double p = rng.Uniform();
        const std::string where =
            std::string(c.name) + " " + ToString(kernel) + " trial " + std::to_string(trial);

        pass.Reset(s_n, p, state);
        Eigen::VectorXd y;
        pass.Forward(u_n.data(), &y);
        const Eigen::VectorXd y_exact = DoubleOutput(w, layout, s_n, u_n, p, state);
        EXPECT_LE((y - y_exact).lpNorm<Eigen::Infinity>(),
                  2e-5 * (1.0 + y_exact.lpNorm<Eigen::Infinity>()))
            << where;

        // d(dy . y)/du_n against central differences of the double step.
        Eigen::VectorXd g(u_n.size()), fd(u_n.size());
        pass.Backward(dy, g.data());
        for (int i = 0; i < u_n.size(); ++i) {
          Eigen::VectorXd up = u_n, down = u_n;
          up[i] += 1e-6;
          down[i] -= 1e-6;
          fd[i] = (dy.dot(DoubleOutput(w, layout, s_n, up, p, state)) -
                   dy.dot(DoubleOutput(w, layout, s_n, down, p, state))) /
                  2e-6;
        }
        EXPECT_LE((g - fd).norm(), 1e-4 * std::max(1.0, fd.norm())) << where;
      }
    }
  }
}

TEST(FloatControlPass, AKernelTheMachineLacksIsRefusedByName) {
  const Layout layout = Layout::Toy2d();
  const LstmWeights w = Weights({layout.dim(), 8, layout.dim()}, 3);
  const std::vector<InferenceKernel> have = InferenceLstm::AvailableKernels();
  for (InferenceKernel k : {InferenceKernel::kAvx512, InferenceKernel::kAvx2}) {
    if (std::find(have.begin(), have.end(), k) != have.end()) continue;
    try {
      FloatControlPass pass(w, layout, k);
      ADD_FAILURE() << "accepted " << ToString(k);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(ToString(k)), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(FloatControlPass(w, layout).kernel(), have.front());  // kAuto: the fastest
}

}  // namespace
}  // namespace assistopt::core
