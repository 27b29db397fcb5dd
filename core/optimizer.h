// The seam between an objective of the control input and whatever minimises it.
//
// A solver sees a DifferentiableFunction f(u) (value, gradient and, optionally,
// inequality constraints c(u) <= 0 with their Jacobian), a box u_min <= u <= u_max
// and a Budget. It returns a Summary and leaves in `u` the best feasible point it
// has seen: never NaN, never outside the box. Adding a solver: see solvers/README.md.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "core/box.h"

namespace assistopt::core {

// An objective of n parameters. Implementations may keep mutable caches, so one
// instance must not be evaluated from two threads at once.
class DifferentiableFunction {
 public:
  virtual ~DifferentiableFunction() = default;

  virtual int NumParameters() const = 0;

  // Computes f(u) into *cost and, when `gradient` is non-null, df/du into it
  // (n values). Returns false when the value cannot be computed (a rollout went
  // to NaN, say): solvers then back off or stop instead of throwing.
  virtual bool Evaluate(const double* u, double* cost, double* gradient) const = 0;

  // Number m of inequality constraints c_i(u) <= 0. Unconstrained by default.
  virtual int NumConstraints() const { return 0; }

  // Computes c(u) into `values` (m values) and, when `jacobian` is non-null,
  // dc/du row-major into it (m x n values). Returns false on failure.
  virtual bool EvaluateConstraints(const double* /*u*/, double* /*values*/,
                                   double* /*jacobian*/) const {
    return NumConstraints() == 0;
  }
};

// How much work a solve may do. A non-positive limit means "no limit", but at
// least one of the three must be positive.
struct Budget {
  int max_iterations = 5;    // paper: C_iter^test = 5
  int max_evaluations = 0;   // function evaluations (value or value+gradient)
  double max_seconds = 0.0;  // wall time

  bool IsValid(std::string* error) const;
};

enum class Termination {
  kConverged,         // the solver's own convergence test passed
  kIterationLimit,    // Budget::max_iterations reached
  kEvaluationLimit,   // Budget::max_evaluations reached
  kTimeLimit,         // Budget::max_seconds reached
  kNumericalFailure,  // the objective returned false or non-finite values
  kInfeasible,        // constraints could not be satisfied
  kBackendFailure,    // the backend reported an error (message says which)
};

const char* ToString(Termination termination);

// What every solve reports (backend return codes are mapped into it).
struct Summary {
  std::string solver;  // registry name, e.g. "nlopt:lbfgs"
  Termination termination = Termination::kBackendFailure;
  std::string message;        // human-readable reason, backend's words included
  double initial_cost = 0.0;  // f(u0) after projecting u0 into the box
  double final_cost = 0.0;    // f at the returned u
  int iterations = 0;
  int evaluations = 0;                    // objective evaluations
  double seconds = 0.0;                   // wall time of the solve
  double max_constraint_violation = 0.0;  // max(0, max_i c_i(u)) at the returned u

  // True for terminations that leave a usable point (every one does; this says
  // whether the solver itself considers the run a success).
  bool Succeeded() const {
    return termination == Termination::kConverged || termination == Termination::kIterationLimit ||
           termination == Termination::kEvaluationLimit || termination == Termination::kTimeLimit;
  }
};

// What an iteration callback sees after each iteration of a solve (what an "iteration" is
// differs per solver: solvers/README.md's table says).
struct IterationState {
  int iteration = 0;    // 1, 2, ...: Summary::iterations so far
  int evaluations = 0;  // objective evaluations so far
  // The point the solve would return if it stopped now (feasible first for solvers that
  // honour constraints, then lowest cost) and its cost; best_u is valid during the call only.
  double best_cost = std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd* best_u = nullptr;
  double seconds = 0.0;  // since the solve started
};
// Observation only (like a Ceres IterationCallback that always continues): it cannot stop
// or steer the solve, so a trace never changes a result.
using IterationCallback = std::function<void(const IterationState&)>;

// What persists between Minimize calls on one object: only what a solver documents as
// warm-start state. Of the registered ones only Ipopt keeps any (the last solve's
// multipliers, used when warm_start = true and the sizes match); nsgd, NLopt, Ceres and
// CEM keep their options only (CEM seeds its sampler afresh at every solve). Never the
// objective, the box or the budget, which every call passes anew. Callers that want no
// dependence on call order at all make a fresh solver per episode (toy2d/evaluate.h does).
class Optimizer {
 public:
  virtual ~Optimizer() = default;

  // The registry name this solver was built under.
  virtual std::string Name() const = 0;

  // Minimises f inside `box` from the start *u (projected into the box first:
  // u0 may lie outside it). On return *u holds the best feasible point seen,
  // always inside the box and finite, whatever happened.
  virtual Summary Minimize(const DifferentiableFunction& f, const Box& box, const Budget& budget,
                           Eigen::VectorXd* u) = 0;

  // Optional: called on the solving thread after every iteration of every later Minimize
  // (never for `none`, which does not iterate). Empty: no calls. Persists between calls.
  void SetIterationCallback(IterationCallback callback) { on_iteration_ = std::move(callback); }
  const IterationCallback& iteration_callback() const { return on_iteration_; }

 private:
  IterationCallback on_iteration_;
};

}  // namespace assistopt::core
