// The scripted human teacher of the toy game (the paper's "a human can move the
// agent before it touches an obstacle").
//
// Each step it looks ahead: with the agent moving at the proposed u and the
// obstacle at its velocity estimated from the last two observations (it does not
// know the obstacle's future), it predicts the smallest clearance
//   c(u) = min_{k=1..H} |a_t + k dt u - (o_t + k dt v_o)| - (r_agent + r_obstacle)
// over H = lookahead_steps. When c(u_proposed) < margin for reaction_delay + 1
// consecutive steps it takes over: it tries headings around the goal direction
// (both sides, smallest deviation first, keeping the side it chose until it hands
// back) and steers at `speed` along the first one with c >= margin + steer_extra
// (or the one with the largest c when none is safe), plus heading noise. It hands
// back when c(u_proposed) >= margin + release_extra for release_steps steps.
// While it steers, p = 1 and the executed u is its own.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>

#include "toy2d/game.h"

namespace assistopt::toy2d {

struct HumanConfig {
  // Look-ahead horizon H, steps (15 steps = 1.5 s at dt = 0.1).
  int lookahead_steps = 15;
  // Take-over margin on the predicted clearance, arena units; drawn once per
  // episode uniformly in [margin_min, margin_max] (people differ).
  double margin_min = 2.0;
  double margin_max = 6.0;
  // Reaction delay, steps: danger must persist this many steps more before the
  // human acts; drawn once per episode uniformly in [delay_min, delay_max].
  int reaction_delay_min = 1;
  int reaction_delay_max = 3;
  // Extra clearance a steering heading must predict, arena units.
  double steer_extra = 3.0;
  // Hand back when the agent's own proposal predicts margin + release_extra of
  // clearance for release_steps consecutive steps.
  double release_extra = 4.0;
  int release_steps = 3;
  // Steering speed, units/s; <= 0 means GameConfig::nominal_speed.
  double speed = 0.0;
  // Candidate headings: goal direction +- k * heading_step_deg, up to max_deviation_deg.
  double heading_step_deg = 10.0;
  double max_deviation_deg = 150.0;
  // Gaussian noise on the chosen heading, degrees, drawn every step.
  double heading_noise_deg = 5.0;

  bool IsValid(std::string* error) const;
};

class ScriptedHuman {
 public:
  // Throws std::invalid_argument when either config is invalid.
  ScriptedHuman(GameConfig game, HumanConfig config = {});

  // Starts an episode: draws this episode's margin and delay (seed, stream 2).
  void Reset(long long seed);

  struct Decision {
    bool override = false;                        // the human's u is executed, p = 1
    Eigen::Vector2d u = Eigen::Vector2d::Zero();  // the human's u when override
    double clearance = 0.0;                       // c(u_proposed), diagnostics
  };
  // Watches s_t and the agent's proposed u_t (already inside the control box).
  Decision Decide(const Observation& s, const Eigen::Vector2d& proposed_u, int t);

  bool in_control() const { return in_control_; }
  double margin() const { return margin_; }
  int reaction_delay() const { return delay_; }
  // Predicted clearance c(u) from s_t with obstacle velocity v_o (see above).
  double PredictClearance(const Observation& s, const Eigen::Vector2d& obstacle_velocity,
                          const Eigen::Vector2d& u) const;

 private:
  GameConfig game_;
  HumanConfig config_;
  std::mt19937_64 rng_;
  double margin_ = 0.0;
  int delay_ = 0;
  bool in_control_ = false;
  int danger_count_ = 0;
  int clear_count_ = 0;
  int side_ = 0;
  bool has_previous_ = false;
  Eigen::Vector2d previous_obstacle_ = Eigen::Vector2d::Zero();
};

}  // namespace assistopt::toy2d
