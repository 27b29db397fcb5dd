#include "core/optimizer.h"

#include <cmath>
#include <sstream>

#include "core/message.h"

namespace assistopt::core {

bool Box::IsValid(int n, std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (lower.size() != n || upper.size() != n) {
    std::ostringstream os;
    os << "box has " << lower.size() << " lower and " << upper.size() << " upper bounds, expected "
       << n;
    return fail(os.str());
  }
  for (int i = 0; i < n; ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i]) {
      std::ostringstream os;
      os << "box dimension " << i << " has lower " << lower[i] << " > upper " << upper[i]
         << " (or NaN)";
      return fail(os.str());
    }
  }
  return true;
}

void Box::Project(Eigen::Ref<Eigen::VectorXd> u) const {
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (std::isnan(u[i])) {
      // Infinite ends have no centre: fall back to the finite end, else zero.
      const bool lo = std::isfinite(lower[i]), hi = std::isfinite(upper[i]);
      u[i] = lo && hi ? 0.5 * (lower[i] + upper[i]) : lo ? lower[i] : hi ? upper[i] : 0.0;
    }
    u[i] = std::min(std::max(u[i], lower[i]), upper[i]);
  }
}

bool Box::Contains(const Eigen::Ref<const Eigen::VectorXd>& u, double tolerance) const {
  if (u.size() != lower.size()) return false;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (!(u[i] >= lower[i] - tolerance && u[i] <= upper[i] + tolerance)) return false;
  }
  return true;
}

bool Budget::IsValid(std::string* error) const {
  // A negative limit read as "no limit" (hostile input: --max-evaluations -1 ran unbounded).
  if (max_iterations < 0 || max_evaluations < 0 || !(max_seconds >= 0.0 && max_seconds <= 1e9)) {
    if (error)
      *error =
          "budget: max_iterations and max_evaluations must be >= 0 and max_seconds in "
          "[0, 1e9] (0: that limit is off), got " +
          std::to_string(max_iterations) + ", " + std::to_string(max_evaluations) + ", " +
          NumberText(max_seconds);
    return false;
  }
  if (max_iterations <= 0 && max_evaluations <= 0 && max_seconds <= 0.0) {
    if (error) *error = "budget has no limit: set max_iterations, max_evaluations or max_seconds";
    return false;
  }
  return true;
}

const char* ToString(Termination termination) {
  switch (termination) {
    case Termination::kConverged:
      return "converged";
    case Termination::kIterationLimit:
      return "iteration_limit";
    case Termination::kEvaluationLimit:
      return "evaluation_limit";
    case Termination::kTimeLimit:
      return "time_limit";
    case Termination::kNumericalFailure:
      return "numerical_failure";
    case Termination::kInfeasible:
      return "infeasible";
    case Termination::kBackendFailure:
      return "backend_failure";
  }
  return "unknown";
}

}  // namespace assistopt::core
