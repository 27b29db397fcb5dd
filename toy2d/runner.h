// One game with any control source, with or without the scripted human.
//
//   for t = 0 .. : u_t = source.Act(s_t, t) (projected into the box)
//                  if human: the human may replace u_t by its own, then p_t = 1
//                  source.OnExecuted(u_t, p_t, t); s_{t+1} = game.Step(u_t)
//
// Collection runs the initial trajectory with the human; evaluation runs the
// learned controller without it (the paper's Algorithm 1 / 2 stop on p, the
// runner itself never does).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/episode.h"
#include "toy2d/control.h"
#include "toy2d/game.h"
#include "toy2d/human.h"

namespace assistopt::toy2d {

struct EpisodeResult {
  long long seed = 0;
  bool reached = false;         // reached the goal within max_steps
  bool touched = false;         // touched the obstacle at least once
  int steps = 0;                // steps executed (T)
  int touch_steps = 0;          // steps that ended touching
  int first_touch_step = -1;    // index of the first touching step, -1 if none
  int human_steps = 0;          // steps with p = 1
  int human_interventions = 0;  // number of take-overs (runs of p = 1)
  // T + 1 positions s_0 .. s_T.
  std::vector<Eigen::Vector2d> agent;
  std::vector<Eigen::Vector2d> obstacle;
  // T entries each: what the source proposed, what was executed (after the human
  // and the box), and p_t.
  std::vector<Eigen::Vector2d> u_proposed;
  std::vector<Eigen::Vector2d> u;
  std::vector<double> p;
  std::vector<bool> touching;  // after step t
  // Per-step scalars the source reported (StepExtras), T entries, NaN where absent.
  std::map<std::string, std::vector<double>> extras;

  bool success() const { return reached && !touched; }
  // "success" (reached, no touch), "reached_touched", "touch" or "timeout".
  std::string outcome() const;
  // x rows t = 0..T-1: [agent_x, agent_y, obstacle_x, obstacle_y, u_x, u_y, p]
  // (core::Layout::Toy2d()), task "toy2d", seed, outcome; extra holds steps,
  // human_steps, human_interventions, touch_steps.
  core::Episode ToEpisode() const;
};

// Plays one episode. `human` may be null (no human: evaluation). The human and
// the source are Reset(seed) here. Throws std::invalid_argument when the source
// returns a control that is not 2 values.
EpisodeResult RunEpisode(const GameConfig& config, ControlSource& source, long long seed,
                         ScriptedHuman* human = nullptr);
// Same, reusing a Game (saves building a Box2D world per episode).
EpisodeResult RunEpisode(Game& game, ControlSource& source, long long seed,
                         ScriptedHuman* human = nullptr);

}  // namespace assistopt::toy2d
