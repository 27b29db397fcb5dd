// The path-planning game of the paper's section 3: an agent goes from (0, 0) to
// (128, 128) in a 128 x 128 arena while one obstacle moves randomly.
//
//   s_t = (agent_x, agent_y, obstacle_x, obstacle_y)   arena units
//   u_t = agent velocity (u_x, u_y)                    arena units per second,
//         |u_i| <= u_max per component (paper: u_min/max^threshold)
//   agent_{t+1} = clamp_arena(agent_t + dt * u_t)
//   obstacle_{t+1} = the seed's precomputed obstacle path (never depends on u)
//
// A touch is a Box2D contact between the two circles (see world.h). The game
// ends when the agent reaches the goal, on a touch if end_on_touch, or after
// max_steps steps (paper: C_epoch^test = 200).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/box.h"

namespace assistopt::toy2d {

struct GameConfig {
  // Arena side length; the arena is [0, arena_size]^2 (paper: 128).
  double arena_size = 128.0;
  // Agent start and goal centres (paper: (0, 0) and (128, 128)).
  double start_x = 0.0, start_y = 0.0;
  double goal_x = 128.0, goal_y = 128.0;
  // Reached when the agent's centre comes within goal_radius of the goal during a
  // step (swept along the step's segment, so a fast agent cannot jump over it).
  double goal_radius = 4.0;
  // Seconds per step. Speeds below are per second: at 40 units/s one step moves 4.
  double dt = 0.1;
  // Body radii (arena units). A touch is centre distance < agent + obstacle radius.
  double agent_radius = 4.0;
  double obstacle_radius = 8.0;
  // Control bounds, per component: -u_max <= u_i <= u_max (units/s).
  double u_max = 40.0;
  // Speed of the initial (straight-line) trajectory, units/s. 40 -> ~45 steps.
  double nominal_speed = 40.0;
  // Obstacle motion: a smooth random walk. Its start is uniform in the square of
  // half-width obstacle_start_spread around (obstacle_start_x, obstacle_start_y);
  // its heading changes by N(0, obstacle_turn_std) rad per step and its speed by
  // N(0, obstacle_speed_std) units/s per step, clamped to [0, obstacle_max_speed];
  // it reflects off the walls so its centre stays in [radius, size - radius].
  double obstacle_start_x = 64.0, obstacle_start_y = 64.0;
  double obstacle_start_spread = 24.0;
  double obstacle_max_speed = 20.0;
  double obstacle_turn_std = 0.3;
  double obstacle_speed_std = 3.0;
  // Episode length limit (paper: C_epoch^test = 200).
  int max_steps = 200;
  // Whether a touch ends the game. The paper's table has Reach Goal >= Avoid
  // Obstacle (e.g. 100% vs 62%), so its evaluation games went on after a touch:
  // false. Collection may set it true: a touched game is discarded anyway.
  bool end_on_touch = false;
  // Keep the agent's centre inside the arena (a wall); off lets it leave.
  bool clamp_agent_to_arena = true;

  bool IsValid(std::string* error) const;
  // The control box {-u_max, -u_max} .. {u_max, u_max}.
  core::Box ControlBox() const;
  Eigen::Vector2d start() const { return {start_x, start_y}; }
  Eigen::Vector2d goal() const { return {goal_x, goal_y}; }
  double touch_distance() const { return agent_radius + obstacle_radius; }
};

struct Observation {
  Eigen::Vector2d agent = Eigen::Vector2d::Zero();
  Eigen::Vector2d obstacle = Eigen::Vector2d::Zero();
  // s = (agent_x, agent_y, obstacle_x, obstacle_y), core::Layout::Toy2d() order.
  Eigen::VectorXd AsVector() const;
};

// The obstacle's centres at steps 0..steps for a seed: a pure function of
// (config, seed), drawn from its own random stream, so every condition that
// uses the same seed sees the same obstacle.
std::vector<Eigen::Vector2d> ObstaclePath(const GameConfig& config, long long seed, int steps);

// Derives independent 64-bit seeds for named random streams of one episode
// (SplitMix64 of seed and stream). Streams used here: 1 obstacle, 2 human,
// 3 exploration noise; others are free.
std::uint64_t StreamSeed(long long seed, std::uint64_t stream);

struct StepResult {
  Observation observation;     // s_{t+1}
  Eigen::Vector2d u_executed;  // u_t after projection into the control box
  bool touching = false;       // the circles touch at s_{t+1}
  bool new_touch = false;      // a Box2D BeginContact happened in this step
  bool reached = false;        // the goal was reached in this step
  bool done = false;           // the episode is over after this step
};

class ContactWorld;

// One game. Reset(seed) starts an episode; Step(u) advances it by dt.
class Game {
 public:
  // Throws std::invalid_argument when the config is invalid.
  explicit Game(GameConfig config);
  ~Game();
  Game(const Game&) = delete;
  Game& operator=(const Game&) = delete;

  // Starts an episode: the agent at the start, the obstacle at its seed's path[0].
  Observation Reset(long long seed);
  // Executes u (projected into the control box; NaN components become 0) for one
  // step. Throws std::logic_error after the episode is done or before Reset.
  StepResult Step(const Eigen::Vector2d& u);

  const GameConfig& config() const { return config_; }
  const core::Box& control_box() const { return box_; }
  const Observation& observation() const { return observation_; }
  int t() const { return t_; }  // steps executed so far
  bool done() const { return done_; }
  bool reached() const { return reached_; }
  bool touched() const { return touched_; }  // ever, this episode
  int touch_steps() const { return touch_steps_; }
  int first_touch_step() const { return first_touch_step_; }  // step index or -1
  long long seed() const { return seed_; }
  // The whole obstacle path of this episode, max_steps + 1 points.
  const std::vector<Eigen::Vector2d>& obstacle_path() const { return obstacle_path_; }

 private:
  GameConfig config_;
  core::Box box_;
  std::unique_ptr<ContactWorld> world_;
  std::vector<Eigen::Vector2d> obstacle_path_;
  Observation observation_;
  long long seed_ = 0;
  int t_ = 0;
  bool started_ = false, done_ = false, reached_ = false, touched_ = false;
  int touch_steps_ = 0, first_touch_step_ = -1;
};

}  // namespace assistopt::toy2d
