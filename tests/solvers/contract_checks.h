// Checks of the solver contract (solvers/README.md) shared by the solver tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/optimizer.h"

namespace assistopt::solvers::testing {

// What every solve must guarantee, whatever happened: u finite and inside the
// box, the Summary names the solver, says why it stopped, respects the budget,
// and its final cost is f at the returned u.
inline void ExpectContract(const std::string& solver, const core::DifferentiableFunction& f,
                           const core::Box& box, const core::Budget& budget, const core::Summary& s,
                           const Eigen::VectorXd& u) {
  SCOPED_TRACE(solver + ": " + core::ToString(s.termination) + ": " + s.message);
  ASSERT_EQ(u.size(), f.NumParameters());
  EXPECT_TRUE(u.allFinite());
  EXPECT_TRUE(box.Contains(u));
  EXPECT_EQ(s.solver, solver);
  EXPECT_FALSE(s.message.empty());
  EXPECT_GE(s.evaluations, 0);
  if (budget.max_evaluations > 0) {
    EXPECT_LE(s.evaluations, budget.max_evaluations);
  }
  if (budget.max_iterations > 0) {
    EXPECT_LE(s.iterations, budget.max_iterations);
  }
  EXPECT_GE(s.seconds, 0.0);
  EXPECT_GE(s.max_constraint_violation, 0.0);
  if (std::isfinite(s.final_cost)) {
    double cost = 0.0;
    ASSERT_TRUE(f.Evaluate(u.data(), &cost, nullptr));
    EXPECT_NEAR(cost, s.final_cost, 1e-12 * (1.0 + std::abs(cost)));
  } else {
    EXPECT_EQ(s.termination, core::Termination::kNumericalFailure);
  }
}

}  // namespace assistopt::solvers::testing
