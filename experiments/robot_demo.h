// `assistopt robot demo`: one initial-trajectory episode on the simulated PR2 with the
// simulated person, and its outputs (episode, metrics, figures).
#pragma once

#include <string>
#include <vector>

#include "robot/sim/sim_pr2.h"
#include "robot/wash_phase.h"
#include "robot/washing/trajectories.h"

namespace assistopt::experiments {

namespace sim = robot::sim;
using robot::washing::EpisodeRecord;

struct DemoOptions {
  robot::WashPhase phase = robot::WashPhase::kRinse;  // kRinse or kScrub
  std::string object = "round_plate";                 // sim::DishTable() name
  unsigned long long seed = 1;
  int steps = 0;            // 0: the paper's 80 (rinse) / 150 (scrub)
  bool person = true;       // the simulated person assists
  double torso_lift = 0.2;  // m
  bool IsValid(std::string* error) const;
};

struct DemoResult {
  DemoOptions options;
  EpisodeRecord record;
  sim::SimMetrics metrics;
  std::vector<sim::AssistEvent> events;
  double assistance_share = 0;  // share of steps with p = 1
  double wall_seconds = 0;
  double sim_steps_per_second = 0;  // physics steps per wall second (scene updates included)
};

// Throws std::invalid_argument naming a bad value (unknown phase or object, ...).
DemoResult RunDemo(const DemoOptions& options);

// Writes DIR/dataset/ (core dataset format: manifest.json + episode CSV),
// DIR/metrics.json (metrics, options, `run_record_json` under "run"),
// DIR/assistance.csv (the person's pushes: ground truth), DIR/frames.png, DIR/efforts.png.
// Throws std::invalid_argument, writing nothing, when DIR is a prepared phase folder (it holds
// labeller.json or models/).
void WriteDemo(const DemoResult& result, const std::string& directory,
               const std::string& run_record_json = "{}");

}  // namespace assistopt::experiments
