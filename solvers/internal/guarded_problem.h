// The shared wrapper every adapter drives its backend through, so that the
// solver contract (solvers/README.md) holds uniformly:
//  - the start is projected into the box and evaluated first (Summary::initial_cost);
//  - every point handed to f is projected into the box first;
//  - evaluations are counted and the budget (evaluations, wall time) is enforced
//    before each new evaluation; iterations are counted by the adapter;
//  - f returning false, non-finite values and exceptions are caught here: an
//    exception is stored and rethrown by Finish after the backend has unwound,
//    so none crosses a backend's (C) callback;
//  - the best point seen is tracked (feasible first when the solver honours
//    constraints, then lowest cost), and Finish returns it and fills the Summary.
// A one-entry cache keyed on the point means a backend that asks for value,
// gradient, constraints and Jacobian at one point in separate calls pays one
// evaluation.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "core/optimizer.h"

namespace assistopt::solvers::internal {

struct GuardOptions {
  bool needs_gradient = true;              // evaluate the start with its gradient
  bool honours_constraints = false;        // rank points feasible-first
  bool needs_constraint_jacobian = false;  // evaluate dc/du alongside c
  double constraint_tolerance = 1e-6;      // c_i(u) <= tol counts as feasible
  core::IterationCallback on_iteration;    // the Optimizer's, called by SetIterations
};

class GuardedProblem {
 public:
  // Validates the inputs (throws std::invalid_argument: null u, wrong sizes,
  // invalid box or budget), projects *u0 into the box and evaluates it. `f` and `box` are
  // referenced, not copied: they must outlive the guard.
  GuardedProblem(std::string solver, const core::DifferentiableFunction& f, const core::Box& box,
                 const core::Budget& budget, const Eigen::VectorXd* u0, GuardOptions options);

  int n() const { return n_; }
  int m() const { return m_; }
  const core::Box& box() const { return box_; }
  const core::Budget& budget() const { return budget_; }
  // The start, projected into the box.
  const Eigen::VectorXd& start() const { return start_; }

  // f at x (projected into the box). Returns false when the value could not be
  // computed (f returned false, non-finite output, exception) or the budget
  // refused a new evaluation (then StopRequested() is true).
  bool Evaluate(const double* x, double* cost, double* gradient);
  // c at x (projected into the box) and, when jacobian is non-null, dc/du
  // row-major (m x n). Served from the cache when x was just evaluated.
  bool Constraints(const double* x, double* values, double* jacobian);

  // True once the budget is spent (evaluations or time) or f threw: the adapter
  // should stop its backend. Checks the clock.
  bool StopRequested();
  // The adapter's iteration count; each increase calls GuardOptions::on_iteration once
  // with the best point so far (so every solver traces the same way).
  void SetIterations(int iterations);
  int iterations() const { return iterations_; }
  // Budget::max_iterations, or a huge number where it is non-positive.
  int IterationLimit() const;
  int evaluations() const { return evaluations_; }
  double ElapsedSeconds() const;
  int failed_evaluations() const { return failed_evaluations_; }
  bool HasSuccessfulEvaluation() const { return best_.has_value(); }
  // True once f or the iteration callback threw (Finish rethrows it).
  bool Threw() const { return static_cast<bool>(exception_); }

  // Chooses the returned point (the best seen, or with prefer_last the last
  // successfully evaluated one), writes it to *u, fills the Summary. A stop the
  // guard requested (budget, exception) overrides `termination`. Rethrows a
  // stored exception after writing *u.
  core::Summary Finish(core::Termination termination, std::string message, Eigen::VectorXd* u,
                       bool prefer_last = false);

 private:
  struct Point {
    Eigen::VectorXd x;
    double cost = 0.0;
    double violation = 0.0;
  };
  // Whether (cost, violation) ranks before b.
  bool Better(double cost, double violation, const Point& b) const;
  void Record(const Eigen::VectorXd& x, double cost, double violation);
  void RequestStop(core::Termination reason, std::string message);
  bool ComputeConstraints(const Eigen::VectorXd& x, bool with_jacobian, Eigen::VectorXd* values,
                          Eigen::VectorXd* jacobian);

  std::string solver_;
  const core::DifferentiableFunction& f_;
  const core::Box& box_;  // the caller's (Minimize's argument outlives the guard); not copied:
                          // a control step's solve is a few microseconds

  core::Budget budget_;
  GuardOptions options_;
  int n_ = 0;
  int m_ = 0;
  Eigen::VectorXd start_;
  std::chrono::steady_clock::time_point t0_;

  int evaluations_ = 0;
  int failed_evaluations_ = 0;
  int iterations_ = 0;
  std::string first_failure_;
  double initial_cost_ = 0.0;

  std::optional<core::Termination> stop_reason_;
  std::string stop_message_;
  std::exception_ptr exception_;

  // Cache of the last evaluated point.
  Eigen::VectorXd scratch_;
  bool cache_valid_ = false;
  Eigen::VectorXd cache_x_;
  bool cache_ok_ = false;
  double cache_cost_ = 0.0;
  bool cache_has_gradient_ = false;
  Eigen::VectorXd cache_gradient_;
  bool cache_has_constraints_ = false;
  bool cache_has_jacobian_ = false;
  Eigen::VectorXd cache_constraints_;
  Eigen::VectorXd cache_jacobian_;

  std::optional<Point> best_;
  std::optional<Point> last_;
};

}  // namespace assistopt::solvers::internal
