// Data collection (paper section 3.1): play games with the initial trajectory
// and the scripted human; keep a game only when it reached the goal without a
// touch, until C_dataset^train = 150 are kept.
#pragma once

#include <string>
#include <vector>

#include "core/episode.h"
#include "toy2d/control.h"
#include "toy2d/game.h"
#include "toy2d/human.h"
#include "toy2d/runner.h"

namespace assistopt::toy2d {

struct CollectionConfig {
  // Number of successful games to keep (paper: C_dataset^train = 150).
  int num_episodes = 150;
  // Game i of the attempts uses seed first_seed + i (its obstacle, human and
  // noise streams are derived from it). Keep evaluation seeds disjoint.
  long long first_seed = 1;
  // Give up (throw std::runtime_error) after this many games.
  int max_attempts = 10000;
  // The initial trajectory (speed, exploration noise) and the human.
  InitialTrajectoryConfig initial;
  HumanConfig human;
  // End a collection game at its first touch (it is discarded anyway, so the
  // kept games are the same either way; only faster).
  bool stop_on_touch = true;

  bool IsValid(std::string* error) const;
};

struct CollectionReport {
  int attempts = 0;
  int kept = 0;
  int discarded_touch = 0;    // touched at least once
  int discarded_timeout = 0;  // no touch but did not reach the goal
  std::vector<long long> kept_seeds;
  long long kept_steps = 0;
  long long kept_human_steps = 0;  // steps with p = 1 among the kept games
  int kept_with_intervention = 0;  // kept games with at least one p = 1 step
};

// Returns a dataset with core::Layout::Toy2d(), one Episode per kept game (task
// "toy2d", seed, outcome "success"). Throws std::invalid_argument for invalid
// configs and std::runtime_error when max_attempts is reached first.
core::Dataset Collect(const GameConfig& game, const CollectionConfig& config,
                      CollectionReport* report = nullptr,
                      std::vector<EpisodeResult>* kept_results = nullptr);

// How often the straight line alone would touch the obstacle, and how often the
// human prevents it, over seeds first_seed .. first_seed + num_seeds - 1. Both
// conditions play full games (no stop on touch).
struct TeacherEffect {
  int seeds = 0;
  int straight_touched = 0;  // initial trajectory, no human
  int human_touched = 0;     // initial trajectory + human
  int prevented = 0;         // straight touched, with human not
  int human_reached = 0;     // with human: reached the goal
  int human_success = 0;     // with human: reached without touch (kept by Collect)
  int human_intervened = 0;  // with human: at least one p = 1 step
  double straight_touch_rate() const { return seeds ? double(straight_touched) / seeds : 0.0; }
  // Share of the straight line's touches that the human prevents.
  double prevented_rate() const {
    return straight_touched ? double(prevented) / straight_touched : 0.0;
  }
  double success_rate() const { return seeds ? double(human_success) / seeds : 0.0; }
};
TeacherEffect MeasureTeacher(const GameConfig& game, const InitialTrajectoryConfig& initial,
                             const HumanConfig& human, long long first_seed, int num_seeds);

}  // namespace assistopt::toy2d
