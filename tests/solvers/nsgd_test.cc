#include "solvers/nsgd/nsgd.h"

#include <gtest/gtest.h>

#include "solvers/testing/problems.h"
#include "tests/solvers/contract_checks.h"

namespace assistopt::solvers {
namespace {

using testing::MakeBox;
using testing::Quadratic;

TEST(NormalizedSgd, TakesThePapersNormalisedSteps) {
  // f = 4 (u0 - 1)^2 + (u1 + 1)^2 from (0, 0): g = (-8, -2); the step is eps g/|g|.
  Eigen::VectorXd w(2), c(2);
  w << 4.0, 1.0;
  c << 1.0, -1.0;
  const Quadratic f(w, c);
  NsgdOptions options;
  options.epsilon = 0.1;
  options.iterations = 2;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
  const core::Summary s = MakeNsgd(options)->Minimize(f, MakeBox(2, -5, 5), {}, &u);

  Eigen::VectorXd expected = Eigen::VectorXd::Zero(2);
  for (int k = 0; k < 2; ++k) {
    const Eigen::VectorXd g = 2.0 * w.cwiseProduct(expected - c);
    expected -= 0.1 * g / g.norm();
  }
  EXPECT_NEAR((u - expected).norm(), 0.0, 1e-15);
  EXPECT_EQ(s.iterations, 2);
  EXPECT_EQ(s.evaluations, 3);  // two gradients and the last iterate's value
  EXPECT_EQ(s.termination, core::Termination::kIterationLimit);
}

TEST(NormalizedSgd, DefaultsToFiveIterationsFromTheBudget) {
  const Quadratic f(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Constant(3, 10.0));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3);
  const core::Summary s = MakeNsgd()->Minimize(f, MakeBox(3, -20, 20), core::Budget{}, &u);
  EXPECT_EQ(s.iterations, 5);              // core::Budget's default: C_iter^test = 5
  EXPECT_NEAR(u.norm(), 5 * 0.01, 1e-12);  // five steps of epsilon along the diagonal
}

TEST(NormalizedSgd, StaysInsideBounds) {
  // The gradient pushes every coordinate out through u_max.
  const Quadratic f(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Constant(2, 3.0));
  NsgdOptions options;
  options.epsilon = 0.3;
  const core::Box box = MakeBox(2, -0.5, 0.5);
  Eigen::VectorXd u = Eigen::VectorXd::Constant(2, 0.4);
  const core::Budget budget{.max_iterations = 20};
  const core::Summary s = MakeNsgd(options)->Minimize(f, box, budget, &u);
  testing::ExpectContract("nsgd", f, box, budget, s, u);
  EXPECT_EQ(u, Eigen::VectorXd::Constant(2, 0.5));
  EXPECT_EQ(s.termination, core::Termination::kConverged);  // the clipped step is zero
  EXPECT_LT(s.iterations, 20);
}

TEST(NormalizedSgd, ReturnsTheLastIterateUnlessAskedForTheBest) {
  // With a step larger than the distance to the optimum the last iterate overshoots.
  const Quadratic f(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Constant(1, 0.25));
  NsgdOptions options;
  options.epsilon = 0.2;
  options.iterations = 2;  // 0 -> 0.2 -> 0.4
  Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
  MakeNsgd(options)->Minimize(f, MakeBox(1, -1, 1), {}, &u);
  EXPECT_NEAR(u[0], 0.4, 1e-15);
  options.return_best = true;
  u.setZero();
  const core::Summary s = MakeNsgd(options)->Minimize(f, MakeBox(1, -1, 1), {}, &u);
  EXPECT_NEAR(u[0], 0.2, 1e-15);
  EXPECT_NEAR(s.final_cost, 0.05 * 0.05, 1e-15);
}

TEST(NormalizedSgd, StopsAtAZeroGradient) {
  const Quadratic f(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(2));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
  const core::Summary s = MakeNsgd()->Minimize(f, MakeBox(2, -1, 1), {.max_iterations = 5}, &u);
  EXPECT_EQ(s.termination, core::Termination::kConverged);
  EXPECT_EQ(s.iterations, 0);
}

TEST(NormalizedSgd, BudgetCapsTheOptionsIterations) {
  const Quadratic f(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Constant(1, 5.0));
  NsgdOptions options;
  options.iterations = 50;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
  const core::Summary s =
      MakeNsgd(options)->Minimize(f, MakeBox(1, -9, 9), {.max_iterations = 7}, &u);
  EXPECT_EQ(s.iterations, 7);
}

TEST(NormalizedSgd, RejectsInvalidOptions) {
  NsgdOptions options;
  std::string error;
  options.epsilon = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("epsilon"), std::string::npos);
  EXPECT_THROW(MakeNsgd(options), std::invalid_argument);
  options = NsgdOptions{};
  options.iterations = -1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_TRUE(NsgdOptions{}.IsValid(&error));
}

}  // namespace
}  // namespace assistopt::solvers
