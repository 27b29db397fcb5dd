// "No BP" as a solver: the registry's `none`. It leaves u at the start point (projected
// into the box) and evaluates f there once, so its Summary reports f(u0) like every other
// solver's. The paper's No BP condition is this solver, not a flag beside the solver seam
// (issue 12 item 6): a controller always has an optimiser, and "do not optimise" is one of
// them.
#pragma once

#include "core/optimizer.h"

namespace assistopt::core {

class NoOptimizer : public Optimizer {
 public:
  std::string Name() const override { return "none"; }
  // Termination kConverged ("nothing to do"), iterations 0, evaluations 1; kNumericalFailure
  // with NaN costs when f fails there (u is the projected start either way). An exception
  // from f propagates (u is already projected). Broken inputs (null or mis-sized u, a bad
  // box, a budget without a limit) throw std::invalid_argument like every solver's.
  Summary Minimize(const DifferentiableFunction& f, const Box& box, const Budget& budget,
                   Eigen::VectorXd* u) override;
};

}  // namespace assistopt::core
