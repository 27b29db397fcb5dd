#include "core/control_objective.h"

#include <gtest/gtest.h>

#include "tests/core/test_util.h"

namespace assistopt::core {
namespace {

using testing::RelativeError;

struct Scene {
  Layout layout = testing::MakeLayout(3, 2, 3);
  AutoregressiveModel model = testing::RandomModel(layout, 7, 21);
  LstmState state;
  Eigen::VectorXd s;
  ControlReferences refs = ControlReferences::None(layout);
  PredictionWindow window;

  Scene() {
    Rng rng(22);
    // The state after a short random history.
    state = model.InitialState();
    for (int t = 0; t < 4; ++t) {
      Eigen::VectorXd x(layout.dim());
      for (int i = 0; i < layout.dim(); ++i) x[i] = rng.Normal();
      x[layout.p_index()] = 0.0;
      LstmState next;
      Eigen::VectorXd y;
      LstmStep(model.weights(), model.ToInput(x), state, &next, &y);
      state = next;
      window.push_back(y);
    }
    s = Eigen::VectorXd(layout.s_dim());
    for (int i = 0; i < layout.s_dim(); ++i) s[i] = rng.Normal();
    refs.s = Eigen::VectorXd::Constant(layout.s_dim(), 0.3);
    refs.s_mask << false, false, false, true, true;  // s_obj only, as in the paper
    refs.u = Eigen::VectorXd::Constant(layout.u_dim(), -0.4);
    refs.u_mask.setConstant(true);
  }
};

void ExpectGradientMatches(const ControlObjective& f, const Eigen::VectorXd& u) {
  Eigen::VectorXd grad(f.NumParameters());
  double cost = 0;
  ASSERT_TRUE(f.Evaluate(u.data(), &cost, grad.data()));
  auto value = [&](const Eigen::VectorXd& v) {
    double c = 0;
    f.Evaluate(v.data(), &c, nullptr);
    return c;
  };
  for (int i = 0; i < f.NumParameters(); ++i) {
    EXPECT_LE(RelativeError(testing::CentralDifference(value, u, i, 1e-6), grad[i]), 1e-6)
        << "u[" << i << "]";
  }
}

class ObjectiveHorizonTest : public ::testing::TestWithParam<int> {};

TEST_P(ObjectiveHorizonTest, GradientMatchesFiniteDifferences) {
  Scene setup;
  ControlObjectiveOptions options;
  options.beta_s = 0.7;
  options.beta_u = 1.5;
  options.beta_p = 2.0;
  options.horizon = GetParam();
  ControlObjective f(setup.model, options);
  f.Reset(setup.state, setup.s, 0.3, setup.refs, setup.window);
  Rng rng(23);
  Eigen::VectorXd u(f.NumParameters());
  for (int i = 0; i < u.size(); ++i) u[i] = rng.Normal();
  ExpectGradientMatches(f, u);
}

INSTANTIATE_TEST_SUITE_P(Horizons, ObjectiveHorizonTest, ::testing::Values(1, 2, 5));

// The float pass (issue 13's control step): the same objective in float arithmetic. Stated
// tolerances: value within 1e-5 relative of the double pass, gradient within 1e-4 of the
// double gradient's norm, and its own finite differences (step 1e-2: float's rounding makes
// a smaller step meaningless) within 2e-3 relative.
TEST(ControlObjective, TheFloatPassAgreesWithTheDoublePassAndItsOwnFiniteDifferences) {
  Scene setup;
  ControlObjectiveOptions options;
  options.beta_s = 0.7;
  options.beta_u = 1.5;
  options.beta_p = 2.0;
  ControlObjectiveOptions float_options = options;
  float_options.float_pass = true;
  ControlObjective exact(setup.model, options), fast(setup.model, float_options);
  Rng rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    exact.Reset(setup.state, setup.s, 0.3, setup.refs, setup.window);
    fast.Reset(setup.state, setup.s, 0.3, setup.refs, setup.window);
    Eigen::VectorXd u(exact.NumParameters());
    for (int i = 0; i < u.size(); ++i) u[i] = 2.0 * rng.Normal();
    Eigen::VectorXd g_exact(u.size()), g_fast(u.size());
    double v_exact = 0, v_fast = 0;
    ASSERT_TRUE(exact.Evaluate(u.data(), &v_exact, g_exact.data()));
    ASSERT_TRUE(fast.Evaluate(u.data(), &v_fast, g_fast.data()));
    EXPECT_LE(std::abs(v_fast - v_exact), 1e-5 * std::max(1.0, std::abs(v_exact))) << trial;
    EXPECT_LE((g_fast - g_exact).norm(), 1e-4 * std::max(1.0, g_exact.norm())) << trial;
    EXPECT_LE((fast.LastPrediction() - exact.LastPrediction()).lpNorm<Eigen::Infinity>(),
              1e-4 * std::max(1.0, exact.LastPrediction().lpNorm<Eigen::Infinity>()));
    auto value = [&](const Eigen::VectorXd& v) {
      double c = 0;
      fast.Evaluate(v.data(), &c, nullptr);
      return c;
    };
    for (int i = 0; i < u.size(); ++i) {
      const double fd = testing::CentralDifference(value, u, i, 1e-2);
      EXPECT_LE(std::abs(fd - g_fast[i]), 2e-3 * std::max(1.0, g_fast.norm()))
          << "trial " << trial << " u[" << i << "]";
    }
  }
  ControlObjectiveOptions bad = float_options;
  bad.horizon = 2;
  EXPECT_THROW(ControlObjective(setup.model, bad), std::invalid_argument);
}

TEST(ControlObjective, ConstraintJacobianMatchesFiniteDifferences) {
  Scene setup;
  ControlObjectiveOptions options;
  options.horizon = 3;
  options.p_constraint = true;
  options.p_max = 0.4;
  ControlObjective f(setup.model, options);
  f.Reset(setup.state, setup.s, 0.0, setup.refs, setup.window);
  ASSERT_EQ(f.NumConstraints(), 3);
  Eigen::VectorXd u = Eigen::VectorXd::Constant(f.NumParameters(), 0.2);
  Eigen::VectorXd c(3);
  Eigen::MatrixXd jac_rowmajor(f.NumParameters(), 3);  // column k = row k of the Jacobian
  ASSERT_TRUE(f.EvaluateConstraints(u.data(), c.data(), jac_rowmajor.data()));
  for (int k = 0; k < 3; ++k) {
    auto ck = [&](const Eigen::VectorXd& v) {
      Eigen::VectorXd out(3);
      f.EvaluateConstraints(v.data(), out.data(), nullptr);
      return out[k];
    };
    for (int i = 0; i < f.NumParameters(); ++i) {
      EXPECT_LE(RelativeError(testing::CentralDifference(ck, u, i, 1e-6), jac_rowmajor(i, k)),
                1e-6);
    }
  }
  EXPECT_NEAR(c[0] + 0.4, f.LastAssistance()[0], 1e-12);
}

TEST(ControlObjective, HorizonOnePredictionEqualsTheModelStep) {
  Scene setup;
  ControlObjective f(setup.model, ControlObjectiveOptions{});
  f.Reset(setup.state, setup.s, 0.25, setup.refs, setup.window);
  Eigen::VectorXd u(3);
  u << 0.1, -0.2, 0.3;
  double cost;
  ASSERT_TRUE(f.Evaluate(u.data(), &cost, nullptr));
  Eigen::VectorXd x(setup.layout.dim());
  x << setup.s, u, 0.25;
  LstmState next;
  Eigen::VectorXd pred;
  setup.model.Step(setup.state, x, &next, &pred);
  EXPECT_LE((f.LastPrediction() - pred).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ControlObjective, ValueIsThePapersWeightedSumOverTheDeltaWindow) {
  Scene setup;
  ControlObjectiveOptions options;
  options.beta_s = 0.5;
  options.beta_u = 2.0;
  options.beta_p = 3.0;
  ControlObjective f(setup.model, options);
  f.Reset(setup.state, setup.s, 0.0, setup.refs, setup.window);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3);
  double cost;
  ASSERT_TRUE(f.Evaluate(u.data(), &cost, nullptr));
  // Recompute by hand in normalised units: the current prediction and the
  // previous three (window has 4, max_delta = 3).
  const Normalizer& n = setup.model.normalizer();
  std::vector<Eigen::VectorXd> items = {f.LastOutput()};
  for (int k = 0; k < 3; ++k) items.push_back(setup.window[setup.window.size() - 1 - k]);
  const Eigen::VectorXd s_ref =
      ((setup.refs.s - n.offset().head(5)).array() / n.scale().head(5).array()).matrix();
  const Eigen::VectorXd u_ref =
      ((setup.refs.u - n.offset().segment(5, 3)).array() / n.scale().segment(5, 3).array())
          .matrix();
  double ls = 0, lu = 0, lp = 0;
  for (const auto& y : items) {
    for (int i = 3; i < 5; ++i) ls += std::pow(y[i] - s_ref[i], 2);
    for (int i = 0; i < 3; ++i) lu += std::pow(y[5 + i] - u_ref[i], 2);
    const double p = Sigmoid(y[8]);
    lp += -std::log(1.0 - p);  // BCE with p_ref = 0
  }
  const double expected = 0.5 * ls / (4 * 2) + 2.0 * lu / (4 * 3) + 3.0 * lp / 4;
  EXPECT_NEAR(cost, expected, 1e-10);
}

TEST(ControlObjective, ANewResetIsNotAnsweredFromTheCachedRollout) {
  Scene scene;
  ControlObjective f(scene.model, ControlObjectiveOptions{});
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(3, 0.1);
  double c1, c2;
  f.Reset(scene.state, scene.s, 0.0, scene.refs, scene.window);
  ASSERT_TRUE(f.Evaluate(u.data(), &c1, nullptr));
  const Eigen::VectorXd p1 = f.LastPrediction();
  f.Reset(scene.state, scene.s * 2.0, 0.0, scene.refs, scene.window);
  ASSERT_TRUE(f.Evaluate(u.data(), &c2, nullptr));
  EXPECT_NE(c1, c2);
  EXPECT_GT((f.LastPrediction() - p1).norm(), 1e-6);
}

TEST(ControlObjective, RejectsReferencesOfTheWrongSize) {
  Scene setup;
  ControlObjective f(setup.model, ControlObjectiveOptions{});
  ControlReferences bad = setup.refs;
  bad.u = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(f.Reset(setup.state, setup.s, 0.0, bad), std::invalid_argument);
  ControlObjectiveOptions options;
  options.horizon = 0;
  EXPECT_THROW(ControlObjective(setup.model, options), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::core
