// Evaluating a learned controller on the game: N games on consecutive seeds, in parallel
// (results do not depend on the number of workers: each game gets a fresh optimiser from
// the factory and its own seed), the metrics with their intervals, the per-step means of
// the learned source's extras, and the assistance-landscape diagnostic of toy2d.md.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/controller.h"
#include "core/model.h"
#include "core/optimizer.h"
#include "toy2d/game.h"
#include "toy2d/metrics.h"
#include "toy2d/runner.h"

namespace assistopt::toy2d {

// Makes the optimiser of one game (a solver registry entry, say); empty for No BP.
using OptimizerFactory = std::function<std::unique_ptr<core::Optimizer>()>;

// The learned assistance landscape (toy2d.md): on near-obstacle steps, the direction
// -grad_u p_pred at the executed u against the direction away from the obstacle (a - o).
// Chance: mean cosine 0, share 0.5.
struct GradientDiagnostic {
  int near_steps = 0;        // near steps with a non-zero gradient
  double mean_cosine = 0.0;  // mean cos(-grad_u p_pred, a - o)
  double share_away = 0.0;   // share with cosine > 0
  Interval share_ci;         // Wilson 95%
};

// From the "neg_grad_p_x/y" extras LearnedControl reports.
GradientDiagnostic ComputeGradientDiagnostic(const std::vector<EpisodeResult>& episodes,
                                             const GameConfig& game, double near_clearance);

struct EvaluationOptions {
  core::ControllerOptions controller;
  OptimizerFactory optimizer;  // required; No BP: a core::NoOptimizer
  int episodes = 200;
  long long first_seed = 1000000;  // games first_seed .. first_seed + episodes - 1
  int threads = 2;
  double diagnostic_clearance = 8.0;  // "near" the obstacle (arena units)
};

struct EvaluationResult {
  std::vector<EpisodeResult> episodes;
  Metrics metrics;
  double mean_p_pred = 0.0;        // over all evaluated steps
  double share_p_pred_high = 0.0;  // steps with p_pred >= 0.5
  double control_ms_per_step = 0.0;
  int aborts = 0;  // steps with p_pred >= the abort threshold (not acted on here)
  GradientDiagnostic gradient;
};

// Plays the games with LearnedControl over `models` (one model, or an ensemble acting as
// one controller). Throws std::invalid_argument on invalid controller options or a missing
// optimiser factory.
EvaluationResult Evaluate(const std::vector<const core::AutoregressiveModel*>& models,
                          const GameConfig& game, const EvaluationOptions& options);

// Pools results (episodes concatenated, per-step averages weighted by episodes, the
// diagnostic over every part's near steps).
EvaluationResult Pool(const std::vector<EvaluationResult>& parts);

}  // namespace assistopt::toy2d
