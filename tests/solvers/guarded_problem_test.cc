#include "solvers/internal/guarded_problem.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "solvers/testing/problems.h"

namespace assistopt::solvers::internal {
namespace {

// Records how often and where it was evaluated.
class Counting final : public core::DifferentiableFunction {
 public:
  explicit Counting(int m = 0) : m_(m) {}
  int NumParameters() const override { return 2; }
  int NumConstraints() const override { return m_; }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    ++calls;
    last = Eigen::Vector2d(u[0], u[1]);
    *cost = u[0] * u[0] + u[1] * u[1];
    if (gradient) {
      gradient[0] = 2 * u[0];
      gradient[1] = 2 * u[1];
    }
    return true;
  }
  bool EvaluateConstraints(const double* u, double* values, double* jacobian) const override {
    values[0] = 0.5 - u[0];  // feasible when u0 >= 0.5
    if (jacobian) {
      jacobian[0] = -1.0;
      jacobian[1] = 0.0;
    }
    return true;
  }
  mutable int calls = 0;
  mutable Eigen::Vector2d last;

 private:
  int m_;
};

const core::Box kBox = solvers::testing::MakeBox(2, -1.0, 1.0);

TEST(GuardedProblem, EvaluatesTheProjectedStartFirst) {
  const Counting f;
  const Eigen::VectorXd u0 = Eigen::Vector2d(3.0, -0.5);
  GuardedProblem guard("test", f, kBox, {.max_iterations = 1}, &u0, {});
  EXPECT_EQ(f.calls, 1);
  EXPECT_EQ(f.last, Eigen::Vector2d(1.0, -0.5));
  EXPECT_EQ(guard.start(), Eigen::VectorXd(Eigen::Vector2d(1.0, -0.5)));
}

TEST(GuardedProblem, AnswersRepeatedQueriesAtOnePointFromItsCache) {
  const Counting f(1);
  const Eigen::VectorXd u0 = Eigen::Vector2d(0.2, 0.3);
  GuardedProblem guard("test", f, kBox, {.max_iterations = 1}, &u0,
                       {.honours_constraints = true, .needs_constraint_jacobian = true});
  double cost = 0, g[2], c[1], jac[2];
  EXPECT_TRUE(guard.Evaluate(u0.data(), &cost, g));
  EXPECT_TRUE(guard.Constraints(u0.data(), c, jac));
  EXPECT_EQ(f.calls, 1);
  EXPECT_EQ(guard.evaluations(), 1);
  EXPECT_DOUBLE_EQ(c[0], 0.3);
  EXPECT_DOUBLE_EQ(jac[0], -1.0);
}

TEST(GuardedProblem, ProjectsEveryPointBeforeEvaluating) {
  const Counting f;
  const Eigen::VectorXd u0 = Eigen::Vector2d(0.0, 0.0);
  GuardedProblem guard("test", f, kBox, {.max_iterations = 1}, &u0, {});
  const double outside[2] = {5.0, -7.0};
  double cost = 0;
  EXPECT_TRUE(guard.Evaluate(outside, &cost, nullptr));
  EXPECT_EQ(f.last, Eigen::Vector2d(1.0, -1.0));
  EXPECT_DOUBLE_EQ(cost, 2.0);
}

TEST(GuardedProblem, RefusesEvaluationsPastTheBudget) {
  const Counting f;
  const Eigen::VectorXd u0 = Eigen::Vector2d(0.5, 0.5);
  GuardedProblem guard("test", f, kBox, {.max_iterations = 0, .max_evaluations = 2}, &u0, {});
  double cost = 0;
  const double a[2] = {0.1, 0.1}, b[2] = {0.2, 0.2};
  EXPECT_TRUE(guard.Evaluate(a, &cost, nullptr));
  EXPECT_FALSE(guard.Evaluate(b, &cost, nullptr));
  EXPECT_TRUE(guard.StopRequested());
  EXPECT_EQ(f.calls, 2);
  Eigen::VectorXd u;
  const core::Summary s = guard.Finish(core::Termination::kConverged, "backend said so", &u);
  EXPECT_EQ(s.termination, core::Termination::kEvaluationLimit);
  EXPECT_EQ(u, Eigen::VectorXd(Eigen::Vector2d(0.1, 0.1)));  // the best seen
  EXPECT_NE(s.message.find("backend said so"), std::string::npos);
}

TEST(GuardedProblem, RanksFeasiblePointsFirstWhenConstraintsAreHonoured) {
  const Counting f(1);
  const Eigen::VectorXd u0 = Eigen::Vector2d(0.9, 0.0);  // feasible, cost 0.81
  for (const bool honours : {true, false}) {
    GuardedProblem guard("test", f, kBox, {.max_iterations = 1}, &u0,
                         {.honours_constraints = honours});
    const double infeasible[2] = {0.0, 0.0};  // cost 0, violates u0 >= 0.5
    double cost = 0;
    guard.Evaluate(infeasible, &cost, nullptr);
    Eigen::VectorXd u;
    const core::Summary s = guard.Finish(core::Termination::kConverged, "done", &u);
    EXPECT_EQ(u[0], honours ? 0.9 : 0.0);
    EXPECT_DOUBLE_EQ(s.max_constraint_violation, honours ? 0.0 : 0.5);
  }
}

TEST(GuardedProblem, StoresAnExceptionAndRethrowsItFromFinish) {
  class Throwing final : public core::DifferentiableFunction {
   public:
    int NumParameters() const override { return 2; }
    bool Evaluate(const double* u, double* cost, double*) const override {
      if (u[0] > 0.5) throw std::logic_error("broken");
      *cost = u[0];
      return true;
    }
  } f;
  const Eigen::VectorXd u0 = Eigen::Vector2d(0.0, 0.0);
  GuardedProblem guard("test", f, kBox, {.max_iterations = 1}, &u0, {.needs_gradient = false});
  const double bad[2] = {0.9, 0.0}, fine[2] = {0.1, 0.0};
  double cost = 0;
  EXPECT_FALSE(guard.Evaluate(bad, &cost, nullptr));   // no exception escapes here
  EXPECT_FALSE(guard.Evaluate(fine, &cost, nullptr));  // and nothing more is evaluated
  EXPECT_TRUE(guard.StopRequested());
  Eigen::VectorXd u;
  EXPECT_THROW(guard.Finish(core::Termination::kConverged, "", &u), std::logic_error);
  EXPECT_EQ(u, u0);  // the best point was still written
}

}  // namespace
}  // namespace assistopt::solvers::internal
