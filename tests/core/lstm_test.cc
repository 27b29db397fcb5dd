#include "core/lstm.h"

#include <gtest/gtest.h>

#include "core/random.h"
#include "tests/core/test_util.h"

namespace assistopt::core {
namespace {

using testing::RelativeError;

struct Case {
  int input, hidden, output, steps, batch;
};

// L = sum(R .* Y) for a fixed random R, so dL/dY = R.
double LinearLoss(const LstmWeights& w, const Eigen::MatrixXd& x, const Eigen::MatrixXd& r,
                  int steps, int batch) {
  LstmBatchWorkspace ws;
  LstmForward(w, x, steps, batch, &ws);
  return (ws.output.array() * r.array()).sum();
}

class LstmGradientTest : public ::testing::TestWithParam<Case> {};

TEST_P(LstmGradientTest, WeightAndInputGradientsMatchFiniteDifferences) {
  const Case c = GetParam();
  Rng rng(100 + c.input * 7 + c.steps);
  LstmWeights w(LstmShape{c.input, c.hidden, c.output});
  w.InitializeUniform(rng);
  w.flat() *= 3.0;  // saturating gates make the check harder
  const Eigen::Index tb = static_cast<Eigen::Index>(c.steps) * c.batch;
  Eigen::MatrixXd x(c.input, tb), r(c.output, tb);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.Normal();
  for (Eigen::Index i = 0; i < r.size(); ++i) r.data()[i] = rng.Normal();

  LstmBatchWorkspace ws;
  LstmForward(w, x, c.steps, c.batch, &ws);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(w.flat().size());
  Eigen::MatrixXd dx;
  LstmBackward(w, x, r, &ws, &grad, &dx);

  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < w.flat().size(); ++i) {
    LstmWeights wp = w;
    wp.flat()[i] += h;
    LstmWeights wm = w;
    wm.flat()[i] -= h;
    const double fd =
        (LinearLoss(wp, x, r, c.steps, c.batch) - LinearLoss(wm, x, r, c.steps, c.batch)) / (2 * h);
    worst = std::max(worst, RelativeError(fd, grad[i]));
  }
  EXPECT_LE(worst, 1e-6) << "weights";
  worst = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::MatrixXd xp = x, xm = x;
    xp.data()[i] += h;
    xm.data()[i] -= h;
    const double fd =
        (LinearLoss(w, xp, r, c.steps, c.batch) - LinearLoss(w, xm, r, c.steps, c.batch)) / (2 * h);
    worst = std::max(worst, RelativeError(fd, dx.data()[i]));
  }
  EXPECT_LE(worst, 1e-6) << "inputs";
}

INSTANTIATE_TEST_SUITE_P(RandomSizes, LstmGradientTest,
                         ::testing::Values(Case{1, 1, 1, 1, 1}, Case{3, 4, 2, 5, 1},
                                           Case{7, 5, 7, 6, 3}, Case{5, 8, 3, 2, 4},
                                           Case{2, 3, 6, 9, 2}));

TEST(Lstm, SingleStepsReproduceTheBatchedForwardPass) {
  Rng rng(5);
  const int in = 4, hidden = 6, out = 3, steps = 7, batch = 3;
  LstmWeights w(LstmShape{in, hidden, out});
  w.InitializeUniform(rng);
  Eigen::MatrixXd x(in, steps * batch);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.Normal();
  LstmBatchWorkspace ws;
  LstmForward(w, x, steps, batch, &ws);
  for (int b = 0; b < batch; ++b) {
    LstmState state = LstmState::Zero(hidden), next;
    for (int t = 0; t < steps; ++t) {
      Eigen::VectorXd y;
      LstmStep(w, x.col(t * batch + b), state, &next, &y);
      state = next;
      EXPECT_LE((y - ws.output.col(t * batch + b)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((state.h - ws.hidden.col(t * batch + b)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(Lstm, WeightCountMatchesTheBlocks) {
  const LstmShape s{39, 39, 39};
  EXPECT_EQ(s.NumWeights(), 4 * 39 * 39 * 2 + 4 * 39 + 39 * 39 + 39);
}

}  // namespace
}  // namespace assistopt::core
