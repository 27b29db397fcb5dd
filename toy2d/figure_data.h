// The data behind the toy game's figures, as CSV text. `assistopt toy2d reproduce` writes
// it into the results folder and plots/toy2d_figures.py draws trajectories.png,
// assistance.png and learning_curve.png from it, so every figure can be re-drawn from the
// folder alone (plots/redraw.py). Numbers are written in the shortest form that reads back
// to the same double; a missing value is an empty field.
#pragma once

#include <string>
#include <vector>

#include "core/trainer.h"
#include "toy2d/runner.h"

namespace assistopt::toy2d {

// One episode a figure shows: the condition's key and label, and the episode.
struct FigureEpisode {
  std::string condition;  // e.g. "bp_up"
  std::string label;      // e.g. "BP u and p"
  EpisodeResult episode;
};

// figure_episodes.csv: a header, then for each episode one row per time t = 0 .. T:
//   condition,label,seed,outcome,t,agent_x,agent_y,obstacle_x,obstacle_y,touching,u_x,u_y,p,p_pred
// agent/obstacle are the positions s_t (game coordinates: start (0, 0), goal (128, 128));
// touching = 1 when the bodies touch at s_t (t >= 1; 0 at t = 0); u, p and p_pred belong to
// the step from s_t to s_{t+1} and are empty on the last row (t = T); p_pred is empty where
// the source reported none. Throws std::invalid_argument when a condition or label holds a
// comma, a quote or a line break (the CSV is not quoted).
std::string FigureEpisodesCsv(const std::vector<FigureEpisode>& episodes);

// One model's training history.
struct LearningCurve {
  long long collection_first_seed = 0;  // the dataset's first game seed
  long long training_seed = 0;
  bool has_validation = true;  // false: validation_loss is left empty
  std::vector<core::EpochRecord> history;
};

// learning_curve.csv: a header, then one row per model and epoch:
//   collection_first_seed,training_seed,epoch,train_loss,validation_loss
// (the total weighted loss a_s MSE(s) + a_u MSE(u) + a_p BCE(p)).
std::string LearningCurvesCsv(const std::vector<LearningCurve>& curves);

}  // namespace assistopt::toy2d
