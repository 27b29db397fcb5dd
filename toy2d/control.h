// Where the agent's proposed control comes from: the initial trajectory during
// collection, the learned Controller (plugged in by core/experiments) during
// evaluation, an oracle plan, a test fake. The episode runner (runner.h) calls,
// for each step t:  u_t = Act(s_t, t) -> [human may override] -> OnExecuted(u, p).
#pragma once

#include <Eigen/Core>
#include <map>
#include <random>
#include <string>

#include "toy2d/game.h"

namespace assistopt::toy2d {

// Per-step scalars a source reports next to its control, e.g. {"p_pred", 0.1},
// {"control_ms", 0.4}. The runner stores each key as a per-step series (NaN on
// steps where the key was not reported).
using StepExtras = std::map<std::string, double>;

class ControlSource {
 public:
  virtual ~ControlSource() = default;
  // Called once at the start of each episode, with the episode's seed.
  virtual void Reset(long long /*seed*/) {}
  // Proposes u_t (2 values, arena units per second) for the observation s_t at
  // step t (0-based). The runner projects it into the control box. `extras` is
  // never null; write any per-step scalars into it.
  virtual Eigen::VectorXd Act(const Observation& s, int t, StepExtras* extras) = 0;
  // Tells the source what was executed at step t: u_t after the human's override
  // and projection, and p_t (1 when the human's correction was executed). An
  // autoregressive source appends x_t = (s_t, u_t, p_t) to its history here.
  virtual void OnExecuted(const Eigen::VectorXd& /*u*/, double /*p*/, int /*t*/) {}
};

// u = unit(goal - agent) * speed, recomputed from the current position each step.
// Near the goal the length is capped so that the step lands on the goal.
Eigen::Vector2d StraightLineControl(const GameConfig& config, const Eigen::Vector2d& agent,
                                    double speed);

struct InitialTrajectoryConfig {
  // Speed along the straight line, units/s; <= 0 means GameConfig::nominal_speed.
  double speed = 0.0;
  // Exploration noise on the agent's own control (toy2d.md: the single most
  // important open choice). AR(1) per component: n_t = rho n_{t-1} +
  // sqrt(1 - rho^2) * std * N(0, 1), added to u. std in units/s; 0 = the paper
  // read literally (a noise-free straight line).
  double exploration_std = 0.0;
  double exploration_correlation = 0.8;  // rho in [0, 1)

  bool IsValid(std::string* error) const;
};

// The paper's initial trajectory: straight from start to goal at a nominal speed,
// optionally with exploration noise (seeded from the episode seed, stream 3).
class InitialTrajectory final : public ControlSource {
 public:
  InitialTrajectory(GameConfig game, InitialTrajectoryConfig config = {});
  void Reset(long long seed) override;
  Eigen::VectorXd Act(const Observation& s, int t, StepExtras* extras) override;

 private:
  GameConfig game_;
  InitialTrajectoryConfig config_;
  std::mt19937_64 rng_;
  Eigen::Vector2d noise_ = Eigen::Vector2d::Zero();
};

}  // namespace assistopt::toy2d
