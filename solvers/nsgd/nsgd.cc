#include "solvers/nsgd/nsgd.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/message.h"
#include "solvers/internal/guarded_problem.h"

namespace assistopt::solvers {

bool NsgdOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  // 1e6: far beyond any step a box allows, below where the step overflows (1e308 gave "nan").
  if (!(epsilon > 0.0 && epsilon <= 1e6)) return fail("epsilon must lie in (0, 1e6]");
  if (iterations < 0) return fail("iterations must be >= 0 (0 = Budget::max_iterations)");
  if (!(gradient_tolerance >= 0.0)) return fail("gradient_tolerance must be >= 0");
  return true;
}

namespace {

class NormalizedSgd final : public core::Optimizer {
 public:
  explicit NormalizedSgd(const NsgdOptions& options) : options_(options) {
    std::string error;
    if (!options_.IsValid(&error)) throw std::invalid_argument("nsgd: " + error);
  }

  std::string Name() const override { return "nsgd"; }

  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget& budget, Eigen::VectorXd* u) override {
    internal::GuardedProblem guard("nsgd", f, box, budget, u,
                                   {.needs_gradient = true, .on_iteration = iteration_callback()});
    int steps = guard.IterationLimit();
    if (options_.iterations > 0) steps = std::min(steps, options_.iterations);

    const int n = guard.n();
    Eigen::VectorXd x = guard.start();
    Eigen::VectorXd g(n), previous(n);
    double cost = 0.0;
    core::Termination termination = core::Termination::kIterationLimit;
    std::string message;
    int k = 0;
    for (; k < steps; ++k) {
      if (!guard.Evaluate(x.data(), &cost, g.data())) {
        termination = core::Termination::kNumericalFailure;
        message = "gradient could not be evaluated at step " + std::to_string(k + 1);
        break;
      }
      const double norm = g.norm();
      if (norm <= options_.gradient_tolerance || norm == 0.0) {
        termination = core::Termination::kConverged;
        message = "gradient norm " + core::NumberText(norm) + " <= tolerance";
        break;
      }
      previous = x;
      x -= (options_.epsilon / norm) * g;
      box.Project(x);
      guard.SetIterations(k + 1);
      if (x == previous) {  // every moving component is clipped: a box-constrained stationary point
        termination = core::Termination::kConverged;
        message = "the clipped step is zero (stationary on the box)";
        break;
      }
    }
    if (termination == core::Termination::kIterationLimit) {
      message = std::to_string(k) + " normalised steps taken";
      // Evaluate the last iterate so that it can be returned with its cost.
      if (!guard.Evaluate(x.data(), &cost, nullptr)) {
        termination = core::Termination::kNumericalFailure;
        message += "; the last iterate could not be evaluated, returning the one before";
      }
    }
    return guard.Finish(termination, message, u, !options_.return_best);
  }

 private:
  NsgdOptions options_;
};

}  // namespace

std::unique_ptr<core::Optimizer> MakeNsgd(const NsgdOptions& options) {
  return std::make_unique<NormalizedSgd>(options);
}

}  // namespace assistopt::solvers
