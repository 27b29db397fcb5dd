#include "toy2d/game.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "toy2d/world.h"

namespace assistopt::toy2d {

bool GameConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const char* why) {
    if (error) {
      std::ostringstream os;
      os << "toy2d::GameConfig." << field << " = " << value << ": " << why;
      *error = os.str();
    }
    return false;
  };
  // Upper bounds too (issue 15 D6): .inf or 1e308 ran to a meaningless table, a huge
  // max_steps ended in std::bad_alloc. The limits are far beyond any sensible game.
  constexpr double kMaxLength = 1e4, kMaxSpeed = 1e4;
  constexpr int kMaxSteps = 100000;
  if (!(arena_size > 0.0 && arena_size <= kMaxLength))
    return fail("arena_size", arena_size, "must lie in (0, 1e4]");
  auto inside = [&](double v) { return v >= 0.0 && v <= arena_size; };
  if (!inside(start_x)) return fail("start_x", start_x, "must lie in [0, arena_size]");
  if (!inside(start_y)) return fail("start_y", start_y, "must lie in [0, arena_size]");
  if (!inside(goal_x)) return fail("goal_x", goal_x, "must lie in [0, arena_size]");
  if (!inside(goal_y)) return fail("goal_y", goal_y, "must lie in [0, arena_size]");
  if (!(goal_radius > 0.0 && goal_radius <= arena_size)) {
    return fail("goal_radius", goal_radius, "must lie in (0, arena_size]");
  }
  if (!(dt > 0.0 && dt <= 10.0)) return fail("dt", dt, "must lie in (0, 10] s");
  if (!(agent_radius > 0.0 && 2.0 * agent_radius < arena_size)) {
    return fail("agent_radius", agent_radius, "must lie in (0, arena_size / 2)");
  }
  if (!(obstacle_radius > 0.0)) return fail("obstacle_radius", obstacle_radius, "must be > 0");
  if (!(2.0 * obstacle_radius < arena_size)) {
    return fail("obstacle_radius", obstacle_radius, "must be < arena_size / 2");
  }
  if (!(u_max > 0.0 && u_max <= kMaxSpeed)) return fail("u_max", u_max, "must lie in (0, 1e4]");
  if (!(nominal_speed > 0.0 && nominal_speed <= kMaxSpeed)) {
    return fail("nominal_speed", nominal_speed, "must lie in (0, 1e4]");
  }
  if (!inside(obstacle_start_x))
    return fail("obstacle_start_x", obstacle_start_x, "must lie in [0, arena_size]");
  if (!inside(obstacle_start_y))
    return fail("obstacle_start_y", obstacle_start_y, "must lie in [0, arena_size]");
  if (!(obstacle_start_spread >= 0.0 && obstacle_start_spread <= arena_size)) {
    return fail("obstacle_start_spread", obstacle_start_spread, "must lie in [0, arena_size]");
  }
  if (!(obstacle_max_speed >= 0.0)) {
    return fail("obstacle_max_speed", obstacle_max_speed, "must be >= 0");
  }
  if (!(obstacle_turn_std >= 0.0 && obstacle_turn_std <= 10.0)) {
    return fail("obstacle_turn_std", obstacle_turn_std, "must lie in [0, 10] rad");
  }
  if (!(obstacle_speed_std >= 0.0 && obstacle_speed_std <= kMaxSpeed)) {
    return fail("obstacle_speed_std", obstacle_speed_std, "must lie in [0, 1e4]");
  }
  if (!(obstacle_max_speed * dt < 2.0 * obstacle_radius)) {
    return fail("obstacle_max_speed", obstacle_max_speed,
                "one step (speed * dt) must be shorter than the obstacle's diameter");
  }
  if (max_steps <= 0 || max_steps > kMaxSteps)
    return fail("max_steps", max_steps, "must lie in [1, 100000]");
  return true;
}

core::Box GameConfig::ControlBox() const {
  core::Box box;
  box.lower = Eigen::VectorXd::Constant(2, -u_max);
  box.upper = Eigen::VectorXd::Constant(2, u_max);
  return box;
}

Eigen::VectorXd Observation::AsVector() const {
  Eigen::VectorXd s(4);
  s << agent.x(), agent.y(), obstacle.x(), obstacle.y();
  return s;
}

std::uint64_t StreamSeed(long long seed, std::uint64_t stream) {
  // SplitMix64 over (seed, stream): consecutive seeds give unrelated streams.
  std::uint64_t z = static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ull +
                    (stream + 1) * 0xD1B54A32D192ED03ull;
  for (int i = 0; i < 2; ++i) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
  }
  return z;
}

std::vector<Eigen::Vector2d> ObstaclePath(const GameConfig& config, long long seed, int steps) {
  std::mt19937_64 rng(StreamSeed(seed, 1));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double lo = config.obstacle_radius, hi = config.arena_size - config.obstacle_radius;
  Eigen::Vector2d p(config.obstacle_start_x + config.obstacle_start_spread * unit(rng),
                    config.obstacle_start_y + config.obstacle_start_spread * unit(rng));
  p = p.cwiseMax(lo).cwiseMin(hi);
  double heading = std::numbers::pi * unit(rng);
  double speed = config.obstacle_max_speed * (0.75 + 0.25 * unit(rng));
  std::vector<Eigen::Vector2d> path;
  path.reserve(steps + 1);
  path.push_back(p);
  for (int t = 0; t < steps; ++t) {
    heading += config.obstacle_turn_std * normal(rng);
    speed =
        std::clamp(speed + config.obstacle_speed_std * normal(rng), 0.0, config.obstacle_max_speed);
    Eigen::Vector2d v(speed * std::cos(heading), speed * std::sin(heading));
    Eigen::Vector2d q = p + config.dt * v;
    // Reflect off the walls (one step is shorter than the free width).
    for (int i = 0; i < 2; ++i) {
      if (q[i] < lo) {
        q[i] = 2.0 * lo - q[i];
        v[i] = -v[i];
      } else if (q[i] > hi) {
        q[i] = 2.0 * hi - q[i];
        v[i] = -v[i];
      }
    }
    heading = std::atan2(v.y(), v.x());
    p = q.cwiseMax(lo).cwiseMin(hi);
    path.push_back(p);
  }
  return path;
}

Game::Game(GameConfig config) : config_(std::move(config)) {
  std::string error;
  if (!config_.IsValid(&error)) throw std::invalid_argument(error);
  box_ = config_.ControlBox();
  world_ = std::make_unique<ContactWorld>(config_.agent_radius, config_.obstacle_radius);
}

Game::~Game() = default;

Observation Game::Reset(long long seed) {
  seed_ = seed;
  obstacle_path_ = ObstaclePath(config_, seed, config_.max_steps);
  observation_.agent = config_.start();
  observation_.obstacle = obstacle_path_[0];
  t_ = 0;
  started_ = true;
  done_ = false;
  reached_ = false;
  touch_steps_ = 0;
  first_touch_step_ = -1;
  // A touch at s_0 (only possible with a config whose obstacle starts on the
  // agent) counts as touched, at step 0.
  touched_ = world_->Place(observation_.agent, observation_.obstacle);
  if (touched_) first_touch_step_ = 0;
  return observation_;
}

StepResult Game::Step(const Eigen::Vector2d& u) {
  if (!started_) throw std::logic_error("toy2d::Game::Step called before Reset");
  if (done_) throw std::logic_error("toy2d::Game::Step called after the episode ended");
  StepResult result;
  Eigen::VectorXd v = u;
  box_.Project(v);  // NaN components become the box centre, 0
  result.u_executed = v;
  const Eigen::Vector2d from = observation_.agent;
  Eigen::Vector2d to = from + config_.dt * result.u_executed;
  if (config_.clamp_agent_to_arena) to = to.cwiseMax(0.0).cwiseMin(config_.arena_size);
  observation_.agent = to;
  observation_.obstacle = obstacle_path_[t_ + 1];
  const int begins = world_->begin_contacts();
  result.touching = world_->Place(observation_.agent, observation_.obstacle);
  result.new_touch = world_->begin_contacts() > begins;
  if (result.touching) {
    if (!touched_) first_touch_step_ = t_;
    touched_ = true;
    ++touch_steps_;
  }
  // Swept goal test: closest point of the segment from -> to.
  const Eigen::Vector2d d = to - from, g = config_.goal() - from;
  const double len2 = d.squaredNorm();
  const double a = len2 > 0.0 ? std::clamp(g.dot(d) / len2, 0.0, 1.0) : 0.0;
  result.reached = (from + a * d - config_.goal()).norm() <= config_.goal_radius;
  reached_ = result.reached;
  ++t_;
  done_ = result.reached || (result.touching && config_.end_on_touch) || t_ >= config_.max_steps;
  result.done = done_;
  result.observation = observation_;
  return result;
}

}  // namespace assistopt::toy2d
