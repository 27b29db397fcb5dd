#include "solvers/nlopt/nlopt_solver.h"

#include <nlopt.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "solvers/internal/guarded_problem.h"

namespace assistopt::solvers {

const char* ToString(NloptAlgorithm algorithm) {
  switch (algorithm) {
    case NloptAlgorithm::kLbfgs:
      return "lbfgs";
    case NloptAlgorithm::kMma:
      return "mma";
    case NloptAlgorithm::kSlsqp:
      return "slsqp";
    case NloptAlgorithm::kBobyqa:
      return "bobyqa";
    case NloptAlgorithm::kCobyla:
      return "cobyla";
  }
  return "unknown";
}

bool NloptOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(ftol_rel >= 0.0) || !(ftol_abs >= 0.0) || !(xtol_rel >= 0.0)) {
    return fail("ftol_rel, ftol_abs and xtol_rel must be >= 0");
  }
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step))
    return fail("initial_step must be >= 0");
  if (lbfgs_memory < 0) return fail("lbfgs_memory must be >= 0");
  if (!(constraint_tolerance >= 0.0)) return fail("constraint_tolerance must be >= 0");
  return true;
}

namespace {

struct AlgorithmTraits {
  nlopt_algorithm id;
  bool gradient;
  bool constraints;
};

AlgorithmTraits Traits(NloptAlgorithm a) {
  switch (a) {
    case NloptAlgorithm::kLbfgs:
      return {NLOPT_LD_LBFGS, true, false};
    case NloptAlgorithm::kMma:
      return {NLOPT_LD_MMA, true, true};
    case NloptAlgorithm::kSlsqp:
      return {NLOPT_LD_SLSQP, true, true};
    case NloptAlgorithm::kBobyqa:
      return {NLOPT_LN_BOBYQA, false, false};
    case NloptAlgorithm::kCobyla:
      return {NLOPT_LN_COBYLA, false, true};
  }
  return {NLOPT_LD_LBFGS, true, false};
}

struct Context {
  internal::GuardedProblem* guard = nullptr;
  nlopt_opt opt = nullptr;
  int calls = 0;
};

// C callbacks: nothing may throw out of them (the guard catches the objective's
// exceptions); on any failure they ask NLopt to stop.
double ObjectiveCallback(unsigned /*n*/, const double* x, double* gradient, void* data) noexcept {
  auto* ctx = static_cast<Context*>(data);
  ++ctx->calls;
  double cost = 0.0;
  if (!ctx->guard->Evaluate(x, &cost, gradient)) {
    nlopt_force_stop(ctx->opt);
    return HUGE_VAL;
  }
  ctx->guard->SetIterations(ctx->guard->evaluations());  // an iteration is one evaluation
  if (ctx->guard->Threw()) nlopt_force_stop(ctx->opt);   // the iteration callback threw
  return cost;
}

void ConstraintCallback(unsigned m, double* result, unsigned /*n*/, const double* x,
                        double* jacobian, void* data) noexcept {
  auto* ctx = static_cast<Context*>(data);
  if (!ctx->guard->Constraints(x, result, jacobian)) {
    for (unsigned i = 0; i < m; ++i) result[i] = HUGE_VAL;
    nlopt_force_stop(ctx->opt);
  }
}

class NloptSolver final : public core::Optimizer {
 public:
  explicit NloptSolver(const NloptOptions& options) : options_(options) {
    std::string error;
    if (!options_.IsValid(&error)) throw std::invalid_argument(Name() + ": " + error);
  }

  std::string Name() const override { return std::string("nlopt:") + ToString(options_.algorithm); }

  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget& budget, Eigen::VectorXd* u) override {
    const AlgorithmTraits traits = Traits(options_.algorithm);
    // Budget: NLopt counts evaluations only; an iteration is one evaluation.
    int max_eval = 0;
    bool iterations_bind = false;
    if (budget.max_evaluations > 0) max_eval = budget.max_evaluations;
    if (budget.max_iterations > 0 && (max_eval == 0 || budget.max_iterations < max_eval)) {
      max_eval = budget.max_iterations;
      iterations_bind = true;
    }
    // Some NLopt algorithms make one call past maxeval: the guard refuses it.
    core::Budget effective = budget;
    effective.max_evaluations = max_eval;
    internal::GuardedProblem guard(
        Name(), f, box, effective, u,
        {.needs_gradient = traits.gradient,
         .honours_constraints = traits.constraints,
         .needs_constraint_jacobian = traits.gradient && traits.constraints,
         .on_iteration = iteration_callback()});
    const unsigned n = static_cast<unsigned>(guard.n());
    nlopt_opt opt = nlopt_create(traits.id, n);
    if (!opt) return guard.Finish(core::Termination::kBackendFailure, "nlopt_create failed", u);
    Context ctx{&guard, opt, 0};

    std::vector<double> lower(box.lower.data(), box.lower.data() + n);
    std::vector<double> upper(box.upper.data(), box.upper.data() + n);
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
    nlopt_set_min_objective(opt, &ObjectiveCallback, &ctx);
    if (traits.constraints && guard.m() > 0) {
      std::vector<double> tol(guard.m(), options_.constraint_tolerance);
      nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(guard.m()), &ConstraintCallback,
                                       &ctx, tol.data());
    }
    if (max_eval > 0) nlopt_set_maxeval(opt, max_eval);
    if (budget.max_seconds > 0.0) nlopt_set_maxtime(opt, budget.max_seconds);
    nlopt_set_ftol_rel(opt, options_.ftol_rel);
    nlopt_set_ftol_abs(opt, options_.ftol_abs);
    nlopt_set_xtol_rel(opt, options_.xtol_rel);
    if (options_.initial_step > 0.0) nlopt_set_initial_step1(opt, options_.initial_step);
    if (options_.lbfgs_memory > 0) nlopt_set_vector_storage(opt, options_.lbfgs_memory);

    std::vector<double> x(guard.start().data(), guard.start().data() + n);
    double value = 0.0;
    const nlopt_result result = nlopt_optimize(opt, x.data(), &value);
    nlopt_destroy(opt);
    // NLopt may call back at a point it already evaluated (the cache answers);
    // an iteration is one evaluation.
    guard.SetIterations(guard.evaluations());

    core::Termination termination = core::Termination::kBackendFailure;
    std::string message = std::string("NLopt ") + nlopt_result_to_string(result);
    switch (result) {
      case NLOPT_SUCCESS:
      case NLOPT_STOPVAL_REACHED:
      case NLOPT_FTOL_REACHED:
      case NLOPT_XTOL_REACHED:
        termination = core::Termination::kConverged;
        break;
      case NLOPT_ROUNDOFF_LIMITED:
        termination = core::Termination::kConverged;
        message += " (roundoff limited progress; the point is usually usable)";
        break;
      case NLOPT_MAXEVAL_REACHED:
        termination = iterations_bind ? core::Termination::kIterationLimit
                                      : core::Termination::kEvaluationLimit;
        break;
      case NLOPT_MAXTIME_REACHED:
        termination = core::Termination::kTimeLimit;
        break;
      case NLOPT_FORCED_STOP:  // only the callbacks force a stop
        termination = core::Termination::kNumericalFailure;
        break;
      case NLOPT_FAILURE:
      case NLOPT_INVALID_ARGS:
      case NLOPT_OUT_OF_MEMORY:
      default:
        termination = core::Termination::kBackendFailure;
        break;
    }
    core::Summary summary = guard.Finish(termination, message, u);
    if (iterations_bind && summary.termination == core::Termination::kEvaluationLimit) {
      summary.termination = core::Termination::kIterationLimit;
    }
    return summary;
  }

 private:
  NloptOptions options_;
};

}  // namespace

std::unique_ptr<core::Optimizer> MakeNlopt(const NloptOptions& options) {
  return std::make_unique<NloptSolver>(options);
}

}  // namespace assistopt::solvers
