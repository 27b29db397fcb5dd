// Oracle baseline: a planner that knows the obstacle's whole future path (which
// no real controller does) and searches the time-expanded space (x, y, t) for
// the fewest steps to the goal without a touch. It bounds from above what any
// controller can reach in reach-and-avoid and from below in steps.
//
// Search: A* over states (position, t); each step the agent moves by dt * u for u
// in `headings` directions at `speed` (plus u = 0 when allow_wait); a state is
// valid when |agent - obstacle_path[t]| >= r_agent + r_obstacle + safety;
// states are merged on a grid of `resolution` units per time step; the heuristic
// is the remaining distance over the largest step (admissible). The plan is then
// replayed through the real Game, so its touches are Box2D's.
#pragma once

#include <string>

#include "toy2d/game.h"
#include "toy2d/runner.h"

namespace assistopt::toy2d {

struct OracleConfig {
  // Planning speed, units/s; <= 0 means GameConfig::nominal_speed (the same speed
  // as the straight line, so steps compare like for like). Capped by the box.
  double speed = 0.0;
  int headings = 32;        // directions 2 pi k / headings
  bool allow_wait = true;   // also u = 0
  double resolution = 1.0;  // state merging grid, arena units
  double safety = 0.5;      // extra clearance, arena units (float rounding in Box2D)
  int max_expansions = 2000000;

  bool IsValid(std::string* error) const;
};

struct OracleResult {
  bool found = false;     // a touch-free plan to the goal within max_steps
  EpisodeResult episode;  // the replayed plan (or the best-effort one)
  long long expansions = 0;
  double seconds = 0.0;
};

OracleResult PlanOracle(const GameConfig& config, long long seed, const OracleConfig& oracle = {});

}  // namespace assistopt::toy2d
