// The toy game's table (paper Table I: Reach Goal?, Avoid Obstacle?, Average
// Step) with 95% intervals: Wilson score intervals for the rates and a Student t
// interval for the mean number of steps over the episodes that reached the goal.
#pragma once

#include <string>
#include <vector>

#include "core/intervals.h"

namespace assistopt::toy2d {

struct EpisodeResult;

using core::Interval;
using core::MeanTInterval;
using core::NormalQuantile;
using core::Spread;
using core::SpreadOf;
using core::StudentTQuantile;
using core::WilsonInterval;

// What one evaluated episode contributes to the table.
struct EpisodeOutcome {
  bool reached = false;
  bool touched = false;
  int steps = 0;
};
EpisodeOutcome OutcomeOf(const EpisodeResult& result);

struct Metrics {
  int episodes = 0;
  int reached = 0;              // reached the goal
  int avoided = 0;              // never touched the obstacle ("Avoid Obstacle?")
  int reached_and_avoided = 0;  // both
  double reach_rate = 0.0, avoid_rate = 0.0, reach_and_avoid_rate = 0.0;
  Interval reach_ci, avoid_ci, reach_and_avoid_ci;
  // Steps over the episodes that reached the goal ("Average Step"); NaN if none.
  double mean_steps = 0.0;
  double std_steps = 0.0;  // sample standard deviation
  Interval mean_steps_ci;
  // Steps over all episodes (timeouts count max_steps), for reference.
  double mean_steps_all = 0.0;

  // One line: "reach 98.0% [93.0, 99.4] avoid ... steps 74.0 [70.1, 77.9] (n=50)".
  std::string Describe() const;
};

Metrics ComputeMetrics(const std::vector<EpisodeOutcome>& outcomes, double confidence = 0.95);
Metrics ComputeMetrics(const std::vector<EpisodeResult>& results, double confidence = 0.95);

// The toy2d.md diagnostic: on steps near the obstacle (clearance |a - o| -
// (r_a + r_o) below near_clearance, at s_t), how often a direction the source
// reported per step (extras dx_key, dy_key; e.g. -grad_u p_pred) points away
// from the obstacle, d . (a - o) > 0. Chance is 0.5. Steps with a missing or
// zero direction are skipped.
struct DirectionDiagnostic {
  int steps = 0;  // near steps with a direction
  int away = 0;   // of them, pointing away
  double share = 0.0;
  Interval ci;  // Wilson
};
DirectionDiagnostic AwayFromObstacle(const std::vector<EpisodeResult>& results, double agent_radius,
                                     double obstacle_radius, double near_clearance,
                                     const std::string& dx_key, const std::string& dy_key,
                                     double confidence = 0.95);

}  // namespace assistopt::toy2d
