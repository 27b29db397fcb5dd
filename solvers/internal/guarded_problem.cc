#include "solvers/internal/guarded_problem.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace assistopt::solvers::internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string DescribeCurrentException() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown exception";
  }
}

}  // namespace

GuardedProblem::GuardedProblem(std::string solver, const core::DifferentiableFunction& f,
                               const core::Box& box, const core::Budget& budget,
                               const Eigen::VectorXd* u0, GuardOptions options)
    : solver_(std::move(solver)), f_(f), box_(box), budget_(budget), options_(options) {
  t0_ = std::chrono::steady_clock::now();
  n_ = f.NumParameters();
  m_ = f.NumConstraints();
  const std::string where = "solver '" + solver_ + "': ";
  if (n_ <= 0)
    throw std::invalid_argument(where + "objective has " + std::to_string(n_) + " parameters");
  if (m_ < 0)
    throw std::invalid_argument(where + "objective has " + std::to_string(m_) + " constraints");
  if (u0 == nullptr) throw std::invalid_argument(where + "u is null");
  if (u0->size() != n_) {
    throw std::invalid_argument(where + "u has " + std::to_string(u0->size()) +
                                " entries, the objective has " + std::to_string(n_) +
                                " parameters");
  }
  std::string error;
  if (!box_.IsValid(n_, &error)) throw std::invalid_argument(where + error);
  if (!budget_.IsValid(&error)) throw std::invalid_argument(where + error);

  start_ = *u0;
  box_.Project(start_);
  scratch_.resize(n_);
  cache_x_.resize(n_);
  cache_gradient_.resize(n_);
  cache_constraints_.resize(m_);
  cache_jacobian_.resize(static_cast<Eigen::Index>(m_) * n_);

  Eigen::VectorXd g(n_);
  double cost = kNaN;
  initial_cost_ =
      Evaluate(start_.data(), &cost, options_.needs_gradient ? g.data() : nullptr) ? cost : kNaN;
}

void GuardedProblem::SetIterations(int iterations) {
  const bool advanced = iterations > iterations_;
  iterations_ = iterations;
  if (!advanced || !options_.on_iteration) return;
  core::IterationState state;
  state.iteration = iterations_;
  state.evaluations = evaluations_;
  if (best_) {
    state.best_cost = best_->cost;
    state.best_u = &best_->x;
  }
  state.seconds = ElapsedSeconds();
  // A throwing callback is treated like a throwing objective: stored, the backend stopped,
  // rethrown by Finish (nothing may cross a backend's C callback).
  try {
    options_.on_iteration(state);
  } catch (...) {
    if (!exception_) exception_ = std::current_exception();
    RequestStop(core::Termination::kNumericalFailure, "the iteration callback threw");
  }
}

double GuardedProblem::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

int GuardedProblem::IterationLimit() const {
  return budget_.max_iterations > 0 ? budget_.max_iterations : std::numeric_limits<int>::max() / 2;
}

void GuardedProblem::RequestStop(core::Termination reason, std::string message) {
  if (stop_reason_) return;  // the first reason wins
  stop_reason_ = reason;
  stop_message_ = std::move(message);
}

bool GuardedProblem::StopRequested() {
  if (!stop_reason_ && budget_.max_seconds > 0.0 && ElapsedSeconds() >= budget_.max_seconds) {
    std::ostringstream os;
    os << "wall-time budget of " << budget_.max_seconds << " s spent";
    RequestStop(core::Termination::kTimeLimit, os.str());
  }
  if (!stop_reason_ && budget_.max_evaluations > 0 && evaluations_ >= budget_.max_evaluations) {
    RequestStop(core::Termination::kEvaluationLimit,
                "evaluation budget of " + std::to_string(budget_.max_evaluations) + " spent");
  }
  return stop_reason_.has_value();
}

bool GuardedProblem::ComputeConstraints(const Eigen::VectorXd& x, bool with_jacobian,
                                        Eigen::VectorXd* values, Eigen::VectorXd* jacobian) {
  bool ok = false;
  try {
    ok = f_.EvaluateConstraints(x.data(), values->data(),
                                with_jacobian ? jacobian->data() : nullptr);
  } catch (...) {
    if (!exception_) exception_ = std::current_exception();
    RequestStop(core::Termination::kNumericalFailure,
                "constraints threw: " + DescribeCurrentException());
    return false;
  }
  return ok && values->allFinite() && (!with_jacobian || jacobian->allFinite());
}

bool GuardedProblem::Evaluate(const double* x, double* cost, double* gradient) {
  scratch_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
  box_.Project(scratch_);
  const bool want_gradient = gradient != nullptr;
  if (cache_valid_ && scratch_ == cache_x_ &&
      (!want_gradient || cache_has_gradient_ || !cache_ok_)) {
    if (!cache_ok_) return false;
    *cost = cache_cost_;
    if (want_gradient) Eigen::Map<Eigen::VectorXd>(gradient, n_) = cache_gradient_;
    return true;
  }
  if (exception_ || StopRequested()) return false;

  ++evaluations_;
  cache_valid_ = true;
  cache_x_ = scratch_;
  cache_has_gradient_ = want_gradient;
  cache_has_constraints_ = false;
  cache_has_jacobian_ = false;
  double value = kNaN;
  bool ok = false;
  try {
    ok = f_.Evaluate(cache_x_.data(), &value, want_gradient ? cache_gradient_.data() : nullptr);
  } catch (...) {
    exception_ = std::current_exception();
    RequestStop(core::Termination::kNumericalFailure,
                "objective threw: " + DescribeCurrentException());
    ok = false;
  }
  std::string why;
  if (ok && !std::isfinite(value)) why = "non-finite cost";
  if (ok && why.empty() && want_gradient && !cache_gradient_.allFinite())
    why = "non-finite gradient";
  if (!ok && why.empty()) why = "objective returned false";
  ok = ok && why.empty() && !exception_;

  double violation = 0.0;
  if (ok && m_ > 0) {
    const bool with_jacobian = options_.needs_constraint_jacobian;
    if (ComputeConstraints(cache_x_, with_jacobian, &cache_constraints_, &cache_jacobian_)) {
      cache_has_constraints_ = true;
      cache_has_jacobian_ = with_jacobian;
      violation = std::max(0.0, cache_constraints_.maxCoeff());
    } else if (options_.honours_constraints || exception_) {
      ok = false;
      why = "constraints returned false or non-finite values";
    } else {
      violation = std::numeric_limits<double>::infinity();
    }
  }
  cache_ok_ = ok;
  if (!ok) {
    if (failed_evaluations_++ == 0) {
      first_failure_ = why + " at evaluation " + std::to_string(evaluations_);
    }
    return false;
  }
  cache_cost_ = value;
  Record(cache_x_, value, violation);
  *cost = value;
  if (want_gradient) Eigen::Map<Eigen::VectorXd>(gradient, n_) = cache_gradient_;
  return true;
}

bool GuardedProblem::Constraints(const double* x, double* values, double* jacobian) {
  if (m_ == 0) return true;
  scratch_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
  box_.Project(scratch_);
  const bool want_jacobian = jacobian != nullptr;
  if (cache_valid_ && scratch_ == cache_x_ && cache_has_constraints_ &&
      (!want_jacobian || cache_has_jacobian_)) {
    Eigen::Map<Eigen::VectorXd>(values, m_) = cache_constraints_;
    if (want_jacobian) {
      Eigen::Map<Eigen::VectorXd>(jacobian, cache_jacobian_.size()) = cache_jacobian_;
    }
    return true;
  }
  if (exception_) return false;
  Eigen::VectorXd v(m_), jac(want_jacobian ? cache_jacobian_.size() : 0);
  Eigen::VectorXd xp = scratch_;
  if (!ComputeConstraints(xp, want_jacobian, &v, &jac)) return false;
  Eigen::Map<Eigen::VectorXd>(values, m_) = v;
  if (want_jacobian) Eigen::Map<Eigen::VectorXd>(jacobian, jac.size()) = jac;
  return true;
}

bool GuardedProblem::Better(double cost, double violation, const Point& b) const {
  if (options_.honours_constraints && m_ > 0) {
    const double tol = options_.constraint_tolerance;
    const bool fa = violation <= tol, fb = b.violation <= tol;
    if (fa != fb) return fa;
    if (!fa && violation != b.violation) return violation < b.violation;
  }
  return cost < b.cost;
}

void GuardedProblem::Record(const Eigen::VectorXd& x, double cost, double violation) {
  // `= Point{}`, not emplace(): clang does not see a nested struct with default member
  // initializers as default-constructible from inside its enclosing class.
  if (!last_) last_ = Point{};
  last_->x = x;
  last_->cost = cost;
  last_->violation = violation;
  if (!best_ || Better(cost, violation, *best_)) {
    if (!best_) best_ = Point{};
    best_->x = x;
    best_->cost = cost;
    best_->violation = violation;
  }
}

core::Summary GuardedProblem::Finish(core::Termination termination, std::string message,
                                     Eigen::VectorXd* u, bool prefer_last) {
  core::Summary s;
  s.solver = solver_;
  s.termination = termination;
  s.message = std::move(message);
  if (stop_reason_) {
    s.termination = *stop_reason_;
    s.message = s.message.empty() ? stop_message_ : stop_message_ + " (backend: " + s.message + ")";
  }
  const Point* chosen = prefer_last && last_ ? &*last_ : best_ ? &*best_ : nullptr;
  if (chosen) {
    *u = chosen->x;
    s.final_cost = chosen->cost;
    s.max_constraint_violation = chosen->violation;
  } else {
    *u = start_;
    s.final_cost = kNaN;
    s.max_constraint_violation = 0.0;
    if (!stop_reason_ || evaluations_ > 0) s.termination = core::Termination::kNumericalFailure;
    s.message += "; no point could be evaluated, returning the projected start";
  }
  if (failed_evaluations_ > 0) {
    s.message += "; " + std::to_string(failed_evaluations_) + " of " +
                 std::to_string(evaluations_) + " evaluations failed (first: " + first_failure_ +
                 ")";
  }
  if (m_ > 0 && chosen && chosen->violation > options_.constraint_tolerance) {
    std::ostringstream os;
    if (options_.honours_constraints) {
      if (s.Succeeded()) s.termination = core::Termination::kInfeasible;
      os << "; constraints violated by " << chosen->violation;
    } else {
      os << "; this solver ignores the " << m_ << " constraint(s): violation " << chosen->violation;
    }
    s.message += os.str();
  }
  s.initial_cost = initial_cost_;
  s.iterations = iterations_;
  s.evaluations = evaluations_;
  s.seconds = ElapsedSeconds();
  if (exception_) std::rethrow_exception(exception_);
  return s;
}

}  // namespace assistopt::solvers::internal
