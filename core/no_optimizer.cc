#include "core/no_optimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace assistopt::core {

Summary NoOptimizer::Minimize(const DifferentiableFunction& f, const Box& box, const Budget& budget,
                              Eigen::VectorXd* u) {
  const auto start = std::chrono::steady_clock::now();
  // The same refusals as every solver (solvers/internal/guarded_problem.cc), so a broken call
  // fails the same way whichever solver a config names.
  const std::string where = "solver 'none': ";
  const int n = f.NumParameters();
  if (n <= 0)
    throw std::invalid_argument(where + "objective has " + std::to_string(n) + " parameters");
  if (u == nullptr) throw std::invalid_argument(where + "u is null");
  if (u->size() != n) {
    throw std::invalid_argument(where + "u has " + std::to_string(u->size()) +
                                " entries, the objective has " + std::to_string(n) + " parameters");
  }
  std::string error;
  if (!box.IsValid(n, &error)) throw std::invalid_argument(where + error);
  if (!budget.IsValid(&error)) throw std::invalid_argument(where + error);

  Summary s;
  s.solver = Name();
  s.initial_cost = s.final_cost = std::numeric_limits<double>::quiet_NaN();
  box.Project(*u);
  double cost = 0.0;
  if (f.Evaluate(u->data(), &cost, nullptr) && std::isfinite(cost)) {
    s.termination = Termination::kConverged;
    s.message = "none: the start point, not optimised";
    s.initial_cost = s.final_cost = cost;
    s.evaluations = 1;
    const int m = f.NumConstraints();
    if (m > 0) {
      std::vector<double> c(m);
      if (f.EvaluateConstraints(u->data(), c.data(), nullptr)) {
        for (double ci : c) s.max_constraint_violation = std::max(s.max_constraint_violation, ci);
      }
    }
  } else {
    s.termination = Termination::kNumericalFailure;
    s.message = "none: the objective could not be evaluated at the start point";
    s.evaluations = 1;
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

}  // namespace assistopt::core
