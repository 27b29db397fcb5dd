// cem: the cross-entropy method, the gradient-free sampling baseline of
// model-based RL (PETS, MBPO, mbrl-lib). Each iteration samples `population`
// controls from N(mean, diag(std^2)) clipped to the box, keeps the `elites`
// lowest-cost ones and refits mean and std to them:
//   mean <- smoothing * mean + (1 - smoothing) * mean(elites), same for std.
// Deterministic: the same seed and inputs give the same result on every call.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/optimizer.h"

namespace assistopt::solvers {

struct CemOptions {
  int population = 64;  // samples per iteration
  int elites = 16;      // samples refitted to, 1 <= elites <= population
  // Iterations (generations). 0 = Budget::max_iterations; a positive budget caps it.
  int iterations = 0;
  // Initial std per dimension, as a fraction of the box width u_max - u_min;
  // taken as an absolute std where a bound is infinite.
  double initial_std = 0.25;
  double min_std = 1e-6;     // converged when every std is below this (units of u)
  double smoothing = 0.0;    // momentum of mean and std, in [0, 1)
  bool include_mean = true;  // sample 0 of each iteration is the current mean
  std::uint64_t seed = 0;    // random seed

  bool IsValid(std::string* error) const;
};

std::unique_ptr<core::Optimizer> MakeCem(const CemOptions& options = {});

}  // namespace assistopt::solvers
