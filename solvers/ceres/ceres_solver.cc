#include "solvers/ceres/ceres_solver.h"

#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "solvers/internal/guarded_problem.h"

namespace assistopt::solvers {

bool CeresOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (lbfgs_rank < 1 || lbfgs_rank > 1000) return fail("lbfgs_rank must lie in [1, 1000]");
  if (!(function_tolerance >= 0.0) || !(gradient_tolerance >= 0.0) ||
      !(parameter_tolerance >= 0.0)) {
    return fail("tolerances must be >= 0");
  }
  if (!(boundary_margin > 0.0 && boundary_margin < 1.0))
    return fail("boundary_margin must be in (0, 1)");
  return true;
}

namespace {

// The change of variables u = T(z) of ceres_solver.h, per dimension.
class BoxMap {
 public:
  explicit BoxMap(const core::Box& box) : box_(box) {}

  // u = T(z) and, when du is non-null, dT/dz.
  void ToU(const double* z, double* u, double* du) const {
    for (int i = 0; i < box_.size(); ++i) {
      const double l = box_.lower[i], h = box_.upper[i];
      const bool fl = std::isfinite(l), fh = std::isfinite(h);
      double value = 0.0, slope = 0.0;
      if (fl && fh) {
        const double c = 0.5 * (l + h), r = 0.5 * (h - l);
        value = c + r * std::sin(z[i]);
        slope = r * std::cos(z[i]);
      } else if (fl) {
        const double s = std::sqrt(1.0 + z[i] * z[i]);
        value = l - 1.0 + s;
        slope = z[i] / s;
      } else if (fh) {
        const double s = std::sqrt(1.0 + z[i] * z[i]);
        value = h + 1.0 - s;
        slope = -z[i] / s;
      } else {
        value = z[i];
        slope = 1.0;
      }
      u[i] = std::clamp(value, l, h);  // rounding must not leave the box
      if (du) du[i] = slope;
    }
  }

  // A z with T(z) = u, with u moved inside by `margin` where it sits on a bound.
  void ToZ(const Eigen::VectorXd& u, double margin, double* z) const {
    for (int i = 0; i < box_.size(); ++i) {
      const double l = box_.lower[i], h = box_.upper[i];
      const bool fl = std::isfinite(l), fh = std::isfinite(h);
      if (fl && fh) {
        const double r = 0.5 * (h - l);
        const double s = r > 0.0 ? (u[i] - 0.5 * (l + h)) / r : 0.0;
        z[i] = std::asin(std::clamp(s, -1.0 + margin, 1.0 - margin));
      } else if (fl) {
        const double d = std::max(u[i] - l, margin);
        z[i] = std::sqrt((d + 1.0) * (d + 1.0) - 1.0);
      } else if (fh) {
        const double d = std::max(h - u[i], margin);
        z[i] = std::sqrt((d + 1.0) * (d + 1.0) - 1.0);
      } else {
        z[i] = u[i];
      }
    }
  }

 private:
  const core::Box& box_;
};

class Function final : public ceres::FirstOrderFunction {
 public:
  Function(internal::GuardedProblem* guard, const BoxMap* map)
      : guard_(guard), map_(map), u_(guard->n()), du_(guard->n()), g_(guard->n()) {}

  bool Evaluate(const double* z, double* cost, double* gradient) const override {
    map_->ToU(z, u_.data(), du_.data());
    if (!guard_->Evaluate(u_.data(), cost, gradient ? g_.data() : nullptr)) return false;
    if (gradient) {
      for (int i = 0; i < guard_->n(); ++i) gradient[i] = g_[i] * du_[i];
    }
    return true;
  }
  int NumParameters() const override { return guard_->n(); }

 private:
  internal::GuardedProblem* guard_;
  const BoxMap* map_;
  mutable Eigen::VectorXd u_, du_, g_;
};

class StopCallback final : public ceres::IterationCallback {
 public:
  explicit StopCallback(internal::GuardedProblem* guard) : guard_(guard) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    guard_->SetIterations(summary.iteration);
    return guard_->StopRequested() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  internal::GuardedProblem* guard_;
};

class CeresSolver final : public core::Optimizer {
 public:
  explicit CeresSolver(const CeresOptions& options) : options_(options) {
    std::string error;
    if (!options_.IsValid(&error)) throw std::invalid_argument("ceres:lbfgs: " + error);
  }

  std::string Name() const override { return "ceres:lbfgs"; }

  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget& budget, Eigen::VectorXd* u) override {
    internal::GuardedProblem guard(Name(), f, box, budget, u,
                                   {.needs_gradient = true, .on_iteration = iteration_callback()});
    const BoxMap map(guard.box());
    std::vector<double> z(guard.n());
    map.ToZ(guard.start(), options_.boundary_margin, z.data());

    StopCallback callback(&guard);
    ceres::GradientProblemSolver::Options o;
    o.line_search_direction_type = ceres::LBFGS;
    o.max_lbfgs_rank = options_.lbfgs_rank;
    o.max_num_iterations = guard.IterationLimit();
    o.max_solver_time_in_seconds = budget.max_seconds > 0.0 ? budget.max_seconds : 1e9;
    o.function_tolerance = options_.function_tolerance;
    o.gradient_tolerance = options_.gradient_tolerance;
    o.parameter_tolerance = options_.parameter_tolerance;
    o.logging_type = ceres::SILENT;
    o.minimizer_progress_to_stdout = false;
    o.callbacks.push_back(&callback);

    core::Termination termination = core::Termination::kBackendFailure;
    std::string message;
    try {
      ceres::GradientProblem problem(new Function(&guard, &map));  // takes ownership
      ceres::GradientProblemSolver::Summary summary;
      ceres::Solve(o, problem, z.data(), &summary);
      message = "Ceres: " + summary.message;
      const int iterations =
          summary.iterations.empty() ? 0 : static_cast<int>(summary.iterations.size()) - 1;
      guard.SetIterations(iterations);
      switch (summary.termination_type) {
        case ceres::CONVERGENCE:
        case ceres::USER_SUCCESS:
          termination = core::Termination::kConverged;
          break;
        case ceres::NO_CONVERGENCE:
          termination = iterations >= o.max_num_iterations ? core::Termination::kIterationLimit
                                                           : core::Termination::kTimeLimit;
          break;
        case ceres::FAILURE:
        case ceres::USER_FAILURE:
        default:
          termination = guard.failed_evaluations() > 0 ? core::Termination::kNumericalFailure
                                                       : core::Termination::kBackendFailure;
          break;
      }
    } catch (const std::exception& e) {
      message = std::string("Ceres threw: ") + e.what();
    }
    return guard.Finish(termination, message, u);
  }

 private:
  CeresOptions options_;
};

}  // namespace

std::unique_ptr<core::Optimizer> MakeCeres(const CeresOptions& options) {
  return std::make_unique<CeresSolver>(options);
}

}  // namespace assistopt::solvers
