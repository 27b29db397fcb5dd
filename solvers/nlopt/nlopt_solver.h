// nlopt:*: one adapter over NLopt 2.7's C API for its gradient-based (L-BFGS,
// MMA, SLSQP) and derivative-free (BOBYQA, COBYLA) algorithms with bounds.
// MMA, SLSQP and COBYLA also honour the objective's inequality constraints
// c(u) <= 0; L-BFGS and BOBYQA ignore them (the Summary reports the violation).
// The result is clamped to the box. NLopt has no iteration count, so an
// iteration here is one objective evaluation: Budget::max_iterations caps the
// evaluations too.
#pragma once

#include <memory>
#include <string>

#include "core/optimizer.h"

namespace assistopt::solvers {

enum class NloptAlgorithm { kLbfgs, kMma, kSlsqp, kBobyqa, kCobyla };

// "lbfgs", "mma", "slsqp", "bobyqa", "cobyla".
const char* ToString(NloptAlgorithm algorithm);

struct NloptOptions {
  NloptAlgorithm algorithm = NloptAlgorithm::kLbfgs;  // chosen by the registry name
  double ftol_rel = 1e-10;                            // stop when |df| / |f| < ftol_rel (0 = off)
  double ftol_abs = 0.0;                              // stop when |df| < ftol_abs (0 = off)
  double xtol_rel = 1e-8;  // stop when every |dx_i| / |x_i| < xtol_rel (0 = off)
  // Derivative-free algorithms: initial step in units of u. 0 = NLopt's choice
  // (a fraction of the box width).
  double initial_step = 0.0;
  int lbfgs_memory = 0;                // L-BFGS/MMA stored updates; 0 = NLopt's default
  double constraint_tolerance = 1e-8;  // c_i(u) <= tol is feasible for NLopt

  bool IsValid(std::string* error) const;
};

std::unique_ptr<core::Optimizer> MakeNlopt(const NloptOptions& options);

}  // namespace assistopt::solvers
