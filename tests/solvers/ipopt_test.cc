#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "solvers/ipopt/ipopt_solver.h"
#include "solvers/testing/problems.h"
#include "tests/solvers/contract_checks.h"
#include "tests/solvers/trained_model_problem.h"

namespace assistopt::solvers {
namespace {

TEST(IpoptSolver, HonoursTheAssistanceRateAsAHardConstraint) {
  const testing::Problem p = testing::AssistanceConstraintProblem();
  Eigen::VectorXd u = p.start;
  const core::Budget budget{.max_iterations = 100};
  const core::Summary s = MakeIpopt()->Minimize(*p.function, p.box, budget, &u);
  testing::ExpectContract("ipopt", *p.function, p.box, budget, s, u);
  EXPECT_EQ(s.termination, core::Termination::kConverged) << s.message;
  EXPECT_LE(s.max_constraint_violation, 1e-6);
  EXPECT_LT((u - p.optimum).norm(), 1e-5);
}

TEST(IpoptSolver, HonoursTheControlObjectivesPConstraint) {
  // The trained model's p prediction as a hard constraint with a tight p_max.
  const auto unconstrained = testing::MakeTrainedModelObjective(false);
  const core::Box box = testing::MakeBox(2, -1, 1);
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(2), u = u0;
  MakeIpopt()->Minimize(*unconstrained.objective, box, {.max_iterations = 100}, &u);
  double free_cost = 0.0;
  unconstrained.objective->Evaluate(u.data(), &free_cost, nullptr);
  const double p_free = unconstrained.objective->LastAssistance()[0];
  const auto constrained = testing::MakeTrainedModelObjective(true, 0.8 * p_free);
  u = u0;
  const core::Summary s =
      MakeIpopt()->Minimize(*constrained.objective, box, {.max_iterations = 200}, &u);
  double cost = 0.0;
  constrained.objective->Evaluate(u.data(), &cost, nullptr);
  EXPECT_LE(constrained.objective->LastAssistance()[0], 0.8 * p_free + 1e-6) << s.message;
  EXPECT_LE(s.max_constraint_violation, 1e-6);
}

// The default barrier update is monotone (Ipopt's own default; faster per solve than the
// adaptive one, solvers/README.md), and both updates still solve the constrained problem.
class IpoptBarrierTest : public ::testing::TestWithParam<const char*> {};

TEST_P(IpoptBarrierTest, ReachesTheConstrainedOptimum) {
  const testing::Problem p = testing::AssistanceConstraintProblem();
  IpoptOptions options;
  options.mu_strategy = GetParam();
  Eigen::VectorXd u = p.start;
  const core::Budget budget{.max_iterations = 100};
  const core::Summary s = MakeIpopt(options)->Minimize(*p.function, p.box, budget, &u);
  EXPECT_EQ(s.termination, core::Termination::kConverged) << s.message;
  EXPECT_LE(s.max_constraint_violation, 1e-6);
  EXPECT_LT((u - p.optimum).norm(), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(MuStrategies, IpoptBarrierTest, ::testing::Values("monotone", "adaptive"));

TEST(IpoptSolver, TheDefaultBarrierUpdateIsMonotone) {
  // The same iterates as an explicit monotone solve, other ones than an adaptive solve.
  const testing::Problem p = testing::AssistanceConstraintProblem();
  const core::Budget budget{.max_iterations = 100};
  IpoptOptions monotone, adaptive;
  monotone.mu_strategy = "monotone";
  adaptive.mu_strategy = "adaptive";
  Eigen::VectorXd u_default = p.start, u_monotone = p.start, u_adaptive = p.start;
  const core::Summary d = MakeIpopt()->Minimize(*p.function, p.box, budget, &u_default);
  const core::Summary m = MakeIpopt(monotone)->Minimize(*p.function, p.box, budget, &u_monotone);
  const core::Summary a = MakeIpopt(adaptive)->Minimize(*p.function, p.box, budget, &u_adaptive);
  EXPECT_EQ(u_default, u_monotone);
  EXPECT_EQ(d.iterations, m.iterations);
  EXPECT_TRUE(u_default != u_adaptive || d.iterations != a.iterations)
      << "the two barrier updates took the same path, so this test cannot tell them apart";
}

TEST(IpoptSolver, WarmStartReusesThePreviousMultipliers) {
  const testing::Problem p = testing::AssistanceConstraintProblem();
  IpoptOptions options;
  options.warm_start = true;
  auto warm = MakeIpopt(options);
  auto cold = MakeIpopt();
  Eigen::VectorXd u = p.start;
  warm->Minimize(*p.function, p.box, {.max_iterations = 100}, &u);
  // The next control step starts near the last solution.
  Eigen::VectorXd u_warm = p.optimum + Eigen::VectorXd::Constant(4, 1e-3), u_cold = u_warm;
  const core::Summary w = warm->Minimize(*p.function, p.box, {.max_iterations = 100}, &u_warm);
  const core::Summary c = cold->Minimize(*p.function, p.box, {.max_iterations = 100}, &u_cold);
  EXPECT_EQ(w.termination, core::Termination::kConverged) << w.message;
  EXPECT_LT((u_warm - p.optimum).norm(), 1e-5);
  EXPECT_LT(w.iterations, c.iterations) << "warm " << w.iterations << " vs cold " << c.iterations;
}

// With MUMPS (not re-entrant: the adapter serialises its solves) and with the dense solver
// (re-entrant: no lock), solves from several threads neither crash nor disturb each other.
class IpoptThreadsTest : public ::testing::TestWithParam<const char*> {};

TEST_P(IpoptThreadsTest, TwoThreadsSolvingAtOnceGetTheSingleThreadedAnswers) {
  IpoptOptions options;
  options.linear_solver = GetParam();
  const testing::Problem p = testing::AssistanceConstraintProblem();
  const core::Budget budget{.max_iterations = 100};
  Eigen::VectorXd reference = p.start;
  MakeIpopt(options)->Minimize(*p.function, p.box, budget, &reference);
  std::vector<Eigen::VectorXd> results(2 * 8, p.start);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 8; ++k) {
        const std::unique_ptr<core::Optimizer> solver = MakeIpopt(options);
        solver->Minimize(*p.function, p.box, budget, &results[8 * t + k]);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const Eigen::VectorXd& u : results) EXPECT_EQ(u, reference);
}

INSTANTIATE_TEST_SUITE_P(LinearSolvers, IpoptThreadsTest, ::testing::Values("dense", "mumps"));

TEST(IpoptSolver, IsQuiet) {
  const testing::Problem p = testing::RosenbrockProblem(2);
  Eigen::VectorXd u = p.start;
  ::testing::internal::CaptureStdout();
  MakeIpopt()->Minimize(*p.function, p.box, {.max_iterations = 50}, &u);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(out, "");
}

TEST(IpoptSolver, RejectsInvalidOptions) {
  IpoptOptions o;
  o.mu_strategy = "probing";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(MakeIpopt(o), std::invalid_argument);
  o = IpoptOptions{};
  o.lbfgs_memory = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o = IpoptOptions{};
  o.linear_solver = "ma57";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("linear_solver"), std::string::npos) << error;
}

}  // namespace
}  // namespace assistopt::solvers
