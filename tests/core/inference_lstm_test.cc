// The float inference path agrees with the double LSTM step it is copied from, on every
// kernel this machine can run.
#include "core/inference_lstm.h"

#include <gtest/gtest.h>

#include "core/model.h"
#include "core/random.h"

namespace assistopt::core {
namespace {

// Weights of a trained model's scale: the PyTorch initialisation stretched by 3, so that
// gates saturate and cells grow as after training.
LstmWeights Weights(const LstmShape& shape, uint64_t seed, double stretch = 3.0) {
  Rng rng(seed);
  LstmWeights w(shape);
  w.InitializeUniform(rng);
  w.flat() *= stretch;
  return w;
}

struct Shape {
  int input, hidden, output;
};

class InferenceLstmTest : public ::testing::TestWithParam<Shape> {};

TEST_P(InferenceLstmTest, EveryKernelFollowsTheDoubleStepOver200Steps) {
  const Shape s = GetParam();
  const LstmWeights w = Weights({s.input, s.hidden, s.output}, 7 + s.hidden);
  for (InferenceKernel kernel : InferenceLstm::AvailableKernels()) {
    const InferenceLstm fast(w, kernel);
    EXPECT_EQ(fast.kernel(), kernel);
    Rng rng(11);
    LstmState a = LstmState::Zero(s.hidden), b;
    LstmState fa = LstmState::Zero(s.hidden), fb;
    Eigen::VectorXd x(s.input), y, fy;
    double worst_y = 0, worst_h = 0, worst_c = 0;
    for (int t = 0; t < 200; ++t) {
      for (int i = 0; i < s.input; ++i) x[i] = 1.5 * rng.Normal();
      LstmStep(w, x, a, &b, &y);
      fast.Step(fa, x, &fb, &fy);
      std::swap(a, b);
      std::swap(fa, fb);
      worst_y = std::max(worst_y, (y - fy).cwiseAbs().maxCoeff() / (1 + y.cwiseAbs().maxCoeff()));
      worst_h = std::max(worst_h, (a.h - fa.h).cwiseAbs().maxCoeff());
      worst_c =
          std::max(worst_c, (a.c - fa.c).cwiseAbs().maxCoeff() / (1 + a.c.cwiseAbs().maxCoeff()));
    }
    EXPECT_LT(worst_y, 2e-5) << ToString(kernel) << ": h " << worst_h << " c " << worst_c;
    EXPECT_LT(worst_h, 2e-5) << ToString(kernel);
    EXPECT_LT(worst_c, 2e-5) << ToString(kernel);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, InferenceLstmTest,
                         ::testing::Values(Shape{39, 39,
                                                 39},  // washing: 160 gate rows, 2 register blocks
                                           Shape{7, 39, 7},    // toy
                                           Shape{5, 3, 2},     // 12 gate rows: padding only
                                           Shape{3, 21, 4}));  // 96 rows: one 80-row block + a tail

TEST(InferenceLstm, SaturatedGatesStayFiniteOnEveryKernel) {
  const LstmWeights w = Weights({39, 39, 39}, 3, 200.0);  // pre-activations in the thousands
  for (InferenceKernel kernel : InferenceLstm::AvailableKernels()) {
    const InferenceLstm fast(w, kernel);
    FloatLstmState st = fast.InitialState();
    Eigen::VectorXf x = Eigen::VectorXf::Constant(39, 50.0f), y;
    for (int t = 0; t < 20; ++t) {
      x = -x;
      fast.Step(st, x, &st, &y);
    }
    EXPECT_TRUE(y.allFinite()) << ToString(kernel);
    EXPECT_TRUE(st.h.allFinite()) << ToString(kernel);
    EXPECT_LE(st.h.cwiseAbs().maxCoeff(), 1.0f) << ToString(kernel);
  }
}

TEST(InferenceLstm, AutoPicksTheFastestKernelAndEigenIsAlwaysThere) {
  const std::vector<InferenceKernel> kernels = InferenceLstm::AvailableKernels();
  ASSERT_FALSE(kernels.empty());
  EXPECT_EQ(kernels.back(), InferenceKernel::kEigen);
  const LstmWeights w = Weights({7, 8, 7}, 1);
  EXPECT_EQ(InferenceLstm(w).kernel(), kernels.front());
  for (InferenceKernel k : {InferenceKernel::kAvx2, InferenceKernel::kAvx512}) {
    if (std::find(kernels.begin(), kernels.end(), k) != kernels.end()) continue;
    try {
      InferenceLstm(w, k);
      ADD_FAILURE() << "accepted an unavailable kernel " << ToString(k);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(ToString(k)), std::string::npos) << e.what();
    }
  }
}

TEST(InferenceLstm, AModelsWeightsGiveItsPrediction) {
  const Layout layout = Layout::Washing();
  const AutoregressiveModel model(layout, Normalizer(layout.dim()), 39, 5);
  const InferenceLstm fast(model.weights());
  EXPECT_EQ(fast.shape(), model.weights().shape());
  Eigen::VectorXd x = Eigen::VectorXd::Constant(39, 0.3), y, fy;
  LstmState a = model.InitialState(), b, fb;
  LstmStep(model.weights(), model.ToInput(x), a, &b, &y);
  fast.Step(a, model.ToInput(x), &fb, &fy);
  EXPECT_LT((model.FromOutput(y) - model.FromOutput(fy)).cwiseAbs().maxCoeff(), 1e-5);
}

}  // namespace
}  // namespace assistopt::core
