// ceres:lbfgs: Ceres 2.1's GradientProblemSolver with an L-BFGS line search.
//
// Bounds: Ceres' gradient solver is unconstrained, so it works on z with a
// smooth change of variables u = T(z) that maps all of R onto the box:
//   both ends finite:  u = c + r sin(z),  c = (l + h) / 2, r = (h - l) / 2;
//   only l finite:     u = l - 1 + sqrt(1 + z^2)   (and mirrored for only h);
//   neither:           u = z;   l == h: u = l (the gradient there is zero).
// Every z gives a u inside the box, and the bounds are reached exactly (at
// z = +-pi/2, or z = 0), so an optimum on a bound is a stationary point in z.
// Because dT/dz = 0 on a bound, a start on a bound is first moved inside by
// `boundary_margin` (a fraction of r, or an absolute distance for one-sided
// bounds); Summary::initial_cost is still f at the projected start.
#pragma once

#include <memory>
#include <string>

#include "core/optimizer.h"

namespace assistopt::solvers {

struct CeresOptions {
  int lbfgs_rank = 20;                 // max_lbfgs_rank
  double function_tolerance = 1e-10;   // |df| / f below this: converged
  double gradient_tolerance = 1e-10;   // max-norm of the projected gradient, in z
  double parameter_tolerance = 1e-10;  // |dz| / (|z| + tol) below this: converged
  double boundary_margin = 1e-3;       // how far a start on a bound is moved inside

  bool IsValid(std::string* error) const;
};

std::unique_ptr<core::Optimizer> MakeCeres(const CeresOptions& options = {});

}  // namespace assistopt::solvers
