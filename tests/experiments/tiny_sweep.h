// The sweep tests' tiny sweep: a base of 8 games, 6 epochs and hidden 8, and three methods
// (no_bp; bp_up over a 2 x 3 grid of beta_p and epsilon; bp_up over the exploration std)
// with 4 validation and 3 test episodes per model: 9 points, 2 models.
#pragma once

#include <string>

#include "core/atomic_file.h"
#include "experiments/sweep.h"

namespace assistopt::experiments::sweep_testing {

inline constexpr const char* kTinyBase =
    "collection:\n  num_episodes: 8\ntraining:\n  hidden: 8\n  epochs: 6\n  patience: 6\n"
    "evaluation:\n  solver: nsgd\n  solver_options: {epsilon: 4.0}\n";
inline constexpr const char* kTinySweep =
    "base: base.yaml\n"
    "seeds:\n  collection: {first: 1, count: 1000}\n  validation: {first: 500000, episodes: 4}\n"
    "  test: {first: 900000, episodes: 3}\n"
    "training_seeds: [1]\njobs: 2\n"
    "methods:\n"
    "  - name: no_bp\n    condition: no_bp\n"
    "  - name: bp_up\n    label: BP u and p\n    condition: bp_up\n"
    "    grid:\n      evaluation.beta_p: [0.1, 10]\n      evaluation.solver_options.epsilon: [1.0, "
    "4.0, 8.0]\n"
    "  - name: explore\n    condition: bp_up\n    grid:\n      collection.initial.exploration_std: "
    "[0.0, 10.0]\n";

// Writes base.yaml and sweep.yaml into `dir` and loads the sweep.
inline SweepConfig TinySweep(const std::string& dir) {
  core::WriteFileAtomically(dir + "/base.yaml", kTinyBase);
  core::WriteFileAtomically(dir + "/sweep.yaml", kTinySweep);
  return LoadSweepConfig(dir + "/sweep.yaml");
}

}  // namespace assistopt::experiments::sweep_testing
