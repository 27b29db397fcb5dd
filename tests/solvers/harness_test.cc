// The shared harness: every registered solver on every problem with a known
// optimum. Adding a solver means adding its row to kExpectations below; a
// registered solver without a row fails HarnessCoversEverySolver.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "solvers/registry.h"
#include "solvers/testing/problems.h"
#include "tests/solvers/contract_checks.h"
#include "tests/solvers/trained_model_problem.h"

namespace assistopt::solvers::testing {
namespace {

// One line per problem: adding the trained-model objective is one more line.
const std::vector<std::function<Problem()>>& Problems() {
  static const std::vector<std::function<Problem()>> problems = {
      BoundedQuadratic,
      [] { return RosenbrockProblem(2); },
      [] { return RosenbrockProblem(14); },
      AssistanceConstraintProblem,
      ModelTrackingProblem,
      TrainedModelProblem,
      TrainedModelConstrainedProblem,
  };
  return problems;
}

// What a solver must achieve on a problem, within its evaluation budget.
struct Expect {
  enum Kind {
    kOptimum,   // |u - u*|_inf <= tol (or f - f* <= tol when u* is not unique)
    kImproves,  // f(u) < f(u0) (a fair claim for methods that cannot converge tightly)
    kStays,     // u = the projected start, f(u) = f(u0) (`none`, the paper's No BP)
  } kind = kImproves;
  double tol = 0.0;
};

constexpr Expect Opt(double tol) { return {Expect::kOptimum, tol}; }
constexpr Expect Imp() { return {Expect::kImproves, 0.0}; }
constexpr Expect Stay() { return {Expect::kStays, 0.0}; }

// Columns: bounded_quadratic, rosenbrock2, rosenbrock14, assistance_constraint, model_tracking,
// trained_model, trained_model_p_max.
// The constraint column is checked only for solvers that honour constraints
// (their u must be feasible and optimal); the others' violation is printed.
const std::map<std::string, std::vector<Expect>>& Expectations() {
  static const std::map<std::string, std::vector<Expect>> table = {
      {"none", {Stay(), Stay(), Stay(), Stay(), Stay(), Stay(), Stay()}},
      {"nsgd", {Opt(2e-2), Imp(), Imp(), Imp(), Imp(), Opt(1e-4), Imp()}},
      {"nlopt:lbfgs", {Opt(1e-6), Opt(1e-4), Opt(1e-4), Imp(), Opt(1e-8), Opt(1e-6), Imp()}},
      {"nlopt:mma", {Opt(1e-6), Opt(1e-3), Opt(1e-3), Opt(1e-4), Opt(1e-6), Opt(1e-6), Opt(1e-5)}},
      {"nlopt:slsqp",
       {Opt(1e-6), Opt(1e-4), Opt(1e-4), Opt(1e-5), Opt(1e-8), Opt(1e-6), Opt(1e-5)}},
      {"nlopt:bobyqa", {Opt(1e-5), Opt(1e-4), Opt(1e-3), Imp(), Opt(1e-6), Opt(1e-6), Imp()}},
      {"nlopt:cobyla", {Opt(1e-4), Imp(), Imp(), Opt(1e-3), Imp(), Opt(1e-6), Opt(1e-5)}},
      {"ipopt", {Opt(1e-6), Opt(1e-4), Opt(1e-4), Opt(1e-5), Opt(1e-8), Opt(1e-6), Opt(1e-5)}},
      {"ceres:lbfgs", {Opt(1e-5), Opt(1e-4), Opt(1e-4), Imp(), Opt(1e-8), Opt(1e-6), Imp()}},
      {"cem", {Opt(1e-2), Imp(), Imp(), Imp(), Imp(), Opt(1e-6), Imp()}},
  };
  return table;
}

constexpr int kEvaluationBudget[] = {2000, 5000, 20000, 3000, 5000, 2000, 2000};

TEST(SolverHarness, HarnessCoversEverySolver) {
  for (const auto& name : RegisteredSolverNames()) {
    const auto it = Expectations().find(name);
    ASSERT_NE(it, Expectations().end()) << name << " has no row in the harness";
    EXPECT_EQ(it->second.size(), Problems().size()) << name;
  }
}

class SolverHarness : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(SolverHarness, ReachesTheKnownOptimum) {
  const auto& [name, index] = GetParam();
  const Problem p = Problems()[index]();
  const auto row = Expectations().find(name);
  ASSERT_NE(row, Expectations().end());
  const Expect expect = row->second[index];
  const bool constrained = p.function->NumConstraints() > 0;
  bool honours = false;
  for (const auto& info : RegisteredSolvers()) {
    if (info.name == name) honours = info.honours_constraints;
  }

  auto solver = MakeOptimizer(name);
  core::Budget budget;
  budget.max_iterations = 0;
  budget.max_evaluations = kEvaluationBudget[index];
  Eigen::VectorXd u = p.start;
  const core::Summary s = solver->Minimize(*p.function, p.box, budget, &u);
  ExpectContract(name, *p.function, p.box, budget, s, u);
  std::cout << "[harness] " << name << " on " << p.name << ": " << core::ToString(s.termination)
            << ", f " << s.initial_cost << " -> " << s.final_cost << " (f* " << p.optimal_cost
            << "), violation " << s.max_constraint_violation << ", " << s.evaluations
            << " evaluations, " << s.iterations << " iterations, " << s.seconds * 1e3 << " ms\n";

  SCOPED_TRACE(s.message);
  EXPECT_TRUE(std::isfinite(s.final_cost));
  if (constrained && honours) {
    EXPECT_LE(s.max_constraint_violation, 1e-6);
    EXPECT_TRUE(s.Succeeded());
  }
  if (expect.kind == Expect::kStays) {
    Eigen::VectorXd projected = p.start;
    p.box.Project(projected);
    EXPECT_EQ(u, projected);
    EXPECT_EQ(s.final_cost, s.initial_cost);
    EXPECT_EQ(s.evaluations, 1);
    return;
  }
  if (expect.kind == Expect::kImproves) {
    if (!constrained || honours) {
      EXPECT_LT(s.final_cost, s.initial_cost);
    }
    return;
  }
  if (p.optimum.size() > 0) {
    EXPECT_LE((u - p.optimum).lpNorm<Eigen::Infinity>(), expect.tol)
        << "u = " << u.transpose() << "\nu* = " << p.optimum.transpose();
  } else {
    EXPECT_LE(s.final_cost - p.optimal_cost, expect.tol);
  }
}

std::string CaseName(const ::testing::TestParamInfo<SolverHarness::ParamType>& info) {
  std::string name = std::get<0>(info.param) + "_" + Problems()[std::get<1>(info.param)]().name;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(AllSolversAllProblems, SolverHarness,
                         ::testing::Combine(::testing::ValuesIn(RegisteredSolverNames()),
                                            ::testing::Range(0, 7)),
                         CaseName);

}  // namespace
}  // namespace assistopt::solvers::testing
