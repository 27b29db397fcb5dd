#include "solvers/cem/cem.h"

#include <gtest/gtest.h>

#include "solvers/testing/problems.h"

namespace assistopt::solvers {
namespace {

testing::Problem Problem() { return testing::RosenbrockProblem(4); }

Eigen::VectorXd Solve(const CemOptions& options, core::Summary* summary = nullptr) {
  const testing::Problem p = Problem();
  Eigen::VectorXd u = p.start;
  const core::Summary s = MakeCem(options)->Minimize(*p.function, p.box, {.max_iterations = 6}, &u);
  if (summary) *summary = s;
  return u;
}

TEST(CrossEntropy, SameSeedGivesTheSameResult) {
  CemOptions options;
  options.seed = 42;
  auto solver = MakeCem(options);
  const testing::Problem p = Problem();
  Eigen::VectorXd a = p.start, b = p.start;
  solver->Minimize(*p.function, p.box, {.max_iterations = 6}, &a);
  solver->Minimize(*p.function, p.box, {.max_iterations = 6}, &b);  // same object, second call
  EXPECT_EQ(a, b);
  EXPECT_EQ(Solve(options), a);  // a fresh object
}

TEST(CrossEntropy, DifferentSeedsGiveDifferentResults) {
  CemOptions a, b;
  a.seed = 1;
  b.seed = 2;
  EXPECT_NE(Solve(a), Solve(b));
}

TEST(CrossEntropy, SpendsPopulationTimesIterationsEvaluations) {
  CemOptions options;
  options.population = 10;
  options.elites = 3;
  core::Summary s;
  Solve(options, &s);
  EXPECT_EQ(s.iterations, 6);
  // The start, then 10 per iteration, less the first mean sample (the start again, cached).
  EXPECT_EQ(s.evaluations, 1 + 6 * 10 - 1);
}

TEST(CrossEntropy, ConvergesWhenTheSpreadCollapses) {
  const testing::Quadratic f(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Constant(2, 0.3));
  CemOptions options;
  options.min_std = 1e-3;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
  const core::Summary s =
      MakeCem(options)->Minimize(f, testing::MakeBox(2, -1, 1), {.max_iterations = 200}, &u);
  EXPECT_EQ(s.termination, core::Termination::kConverged) << s.message;
  EXPECT_LT(s.iterations, 200);
  EXPECT_LT((u - Eigen::VectorXd::Constant(2, 0.3)).norm(), 1e-2);
}

// Found by hostile input: when every sample projects onto the point just evaluated (here a box
// of one point and no minimum spread; there a spread of 1e308), the guard's cache answers them
// all, the evaluation budget never runs out, and with no iteration limit the search never
// ended. It stops once a generation evaluates nothing new.
TEST(CrossEntropy, StopsWhenEverySampleIsThePointJustEvaluated) {
  const testing::Quadratic f(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Constant(2, 0.3));
  CemOptions options;
  options.min_std = 0.0;
  Eigen::VectorXd u = Eigen::VectorXd::Constant(2, 0.5);
  const core::Summary s =
      MakeCem(options)->Minimize(f, testing::MakeBox(2, 0.5, 0.5), {.max_iterations = 1 << 30}, &u);
  EXPECT_EQ(s.termination, core::Termination::kConverged) << s.message;
  EXPECT_NE(s.message.find("was the same point"), std::string::npos) << s.message;
  EXPECT_EQ(s.iterations, 0);
  EXPECT_EQ(u, Eigen::VectorXd::Constant(2, 0.5));
}

TEST(CrossEntropy, RejectsInvalidOptions) {
  std::string error;
  CemOptions o;
  o.elites = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o = CemOptions{};
  o.elites = o.population + 1;
  EXPECT_FALSE(o.IsValid(&error));
  o = CemOptions{};
  o.smoothing = 1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(MakeCem(o), std::invalid_argument);
  o = CemOptions{};
  o.initial_std = 1e308;
  EXPECT_FALSE(o.IsValid(&error));
  o = CemOptions{};
  o.population = 2000000000;
  o.elites = 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("population"), std::string::npos) << error;
  EXPECT_TRUE(CemOptions{}.IsValid(&error));
}

}  // namespace
}  // namespace assistopt::solvers
