#include <gtest/gtest.h>

#include "solvers/nlopt/nlopt_solver.h"
#include "solvers/testing/problems.h"
#include "tests/solvers/contract_checks.h"

namespace assistopt::solvers {
namespace {

NloptOptions With(NloptAlgorithm a) {
  NloptOptions o;
  o.algorithm = a;
  return o;
}

TEST(NloptSolver, MapsTheBindingLimitIntoTheSummary) {
  const testing::Problem p = testing::RosenbrockProblem(2);
  auto solver = MakeNlopt(With(NloptAlgorithm::kLbfgs));
  Eigen::VectorXd u = p.start;
  EXPECT_EQ(solver->Minimize(*p.function, p.box, {.max_iterations = 4, .max_evaluations = 9}, &u)
                .termination,
            core::Termination::kIterationLimit);
  u = p.start;
  EXPECT_EQ(solver->Minimize(*p.function, p.box, {.max_iterations = 9, .max_evaluations = 4}, &u)
                .termination,
            core::Termination::kEvaluationLimit);
  u = p.start;
  const core::Summary s =
      solver->Minimize(*p.function, p.box, {.max_iterations = 0, .max_evaluations = 500}, &u);
  EXPECT_EQ(s.termination, core::Termination::kConverged);
  EXPECT_NE(s.message.find("NLopt"), std::string::npos) << s.message;
}

TEST(NloptSolver, ConstrainedAlgorithmsSatisfyTheAssistanceConstraint) {
  const testing::Problem p = testing::AssistanceConstraintProblem();
  for (const auto a : {NloptAlgorithm::kMma, NloptAlgorithm::kSlsqp, NloptAlgorithm::kCobyla}) {
    SCOPED_TRACE(ToString(a));
    Eigen::VectorXd u = p.start;
    const core::Summary s = MakeNlopt(With(a))->Minimize(
        *p.function, p.box, {.max_iterations = 0, .max_evaluations = 3000}, &u);
    EXPECT_LE(s.max_constraint_violation, 1e-6);
    EXPECT_LT((u - p.optimum).norm(), 1e-3);
  }
}

TEST(NloptSolver, UnconstrainedAlgorithmsReportTheViolation) {
  const testing::Problem p = testing::AssistanceConstraintProblem();
  Eigen::VectorXd u = p.start;
  const core::Summary s =
      MakeNlopt(With(NloptAlgorithm::kLbfgs))
          ->Minimize(*p.function, p.box, {.max_iterations = 0, .max_evaluations = 300}, &u);
  EXPECT_GT(s.max_constraint_violation, 0.1);  // it went to the unconstrained optimum
  EXPECT_NE(s.message.find("ignores the 1 constraint"), std::string::npos) << s.message;
  EXPECT_TRUE(s.Succeeded());
}

TEST(NloptSolver, DerivativeFreeAlgorithmsNeverAskForAGradient) {
  class NoGradient final : public core::DifferentiableFunction {
   public:
    int NumParameters() const override { return 3; }
    bool Evaluate(const double* u, double* cost, double* gradient) const override {
      if (gradient) ++gradient_calls;
      *cost = u[0] * u[0] + (u[1] - 0.5) * (u[1] - 0.5) + u[2] * u[2];
      if (gradient) gradient[0] = gradient[1] = gradient[2] = 0.0;
      return true;
    }
    mutable int gradient_calls = 0;
  } f;
  for (const auto a : {NloptAlgorithm::kBobyqa, NloptAlgorithm::kCobyla}) {
    Eigen::VectorXd u = Eigen::VectorXd::Constant(3, 0.9);
    const core::Summary s = MakeNlopt(With(a))->Minimize(
        f, testing::MakeBox(3, -1, 1), {.max_iterations = 0, .max_evaluations = 400}, &u);
    EXPECT_NEAR(u[1], 0.5, 1e-3) << ToString(a) << ": " << s.message;
  }
  EXPECT_EQ(f.gradient_calls, 0);
}

}  // namespace
}  // namespace assistopt::solvers
