#include "toy2d/control.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace assistopt::toy2d {

Eigen::Vector2d StraightLineControl(const GameConfig& config, const Eigen::Vector2d& agent,
                                    double speed) {
  const Eigen::Vector2d to_goal = config.goal() - agent;
  const double distance = to_goal.norm();
  if (distance < 1e-12) return Eigen::Vector2d::Zero();
  const double magnitude = std::min(speed, distance / config.dt);
  return to_goal / distance * magnitude;
}

bool InitialTrajectoryConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "toy2d::InitialTrajectoryConfig." + why;
    return false;
  };
  if (!(std::fabs(speed) <= 1e4)) return fail("speed must be finite and at most 1e4");
  if (!(exploration_std >= 0.0 && exploration_std <= 1e4))
    return fail("exploration_std must lie in [0, 1e4]");
  if (!(exploration_correlation >= 0.0 && exploration_correlation < 1.0)) {
    return fail("exploration_correlation must lie in [0, 1)");
  }
  return true;
}

InitialTrajectory::InitialTrajectory(GameConfig game, InitialTrajectoryConfig config)
    : game_(std::move(game)), config_(config) {
  std::string error;
  if (!game_.IsValid(&error) || !config_.IsValid(&error)) throw std::invalid_argument(error);
}

void InitialTrajectory::Reset(long long seed) {
  rng_.seed(StreamSeed(seed, 3));
  noise_.setZero();
  if (config_.exploration_std > 0.0) {
    std::normal_distribution<double> normal(0.0, config_.exploration_std);
    noise_ << normal(rng_), normal(rng_);  // stationary start
  }
}

Eigen::VectorXd InitialTrajectory::Act(const Observation& s, int /*t*/, StepExtras* /*extras*/) {
  const double speed = config_.speed > 0.0 ? config_.speed : game_.nominal_speed;
  Eigen::Vector2d u = StraightLineControl(game_, s.agent, speed);
  if (config_.exploration_std > 0.0) {
    const double rho = config_.exploration_correlation;
    std::normal_distribution<double> normal(0.0, 1.0);
    const double k = std::sqrt(1.0 - rho * rho) * config_.exploration_std;
    noise_ = rho * noise_ + k * Eigen::Vector2d(normal(rng_), normal(rng_));
    u += noise_;
  }
  return u;
}

}  // namespace assistopt::toy2d
