// nsgd: the paper's Algorithm 2 (lines 6-8), normalised gradient descent
//   u <- clip(u - epsilon * g / ||g||, u_min^threshold, u_max^threshold),  g = dL_tau/du,
// repeated C_iter^test times (paper: C_iter^test = 5).
#pragma once

#include <memory>
#include <string>

#include "core/optimizer.h"

namespace assistopt::solvers {

struct NsgdOptions {
  // Step length epsilon of Algorithm 2, in units of u. The paper does not state
  // a value; 0.01 suits controls normalised to about [-1, 1].
  double epsilon = 0.01;
  // C_iter^test: number of steps. 0 = take Budget::max_iterations (default 5,
  // the paper's value). A positive Budget::max_iterations still caps it.
  int iterations = 0;
  // Algorithm 2 returns the last iterate (false). true returns the best
  // evaluated iterate instead.
  bool return_best = false;
  // Stop early (converged) when ||g|| <= gradient_tolerance. 0 = only at g = 0.
  double gradient_tolerance = 0.0;

  bool IsValid(std::string* error) const;
};

std::unique_ptr<core::Optimizer> MakeNsgd(const NsgdOptions& options = {});

}  // namespace assistopt::solvers
