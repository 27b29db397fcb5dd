#include "toy2d/human.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace assistopt::toy2d {

bool HumanConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "toy2d::HumanConfig." + why;
    return false;
  };
  // Upper bounds (issue 15 D6: lookahead_steps 1e9 ran past any timeout).
  if (lookahead_steps < 1 || lookahead_steps > 1000)
    return fail("lookahead_steps must lie in [1, 1000]");
  if (reaction_delay_max > 1000) return fail("reaction_delay_max must be <= 1000");
  if (release_steps > 1000) return fail("release_steps must be <= 1000");
  for (const double v : {margin_max, steer_extra, release_extra, std::fabs(speed)}) {
    if (!(v <= 1e4)) return fail("margins, extras and speed must be at most 1e4 (and finite)");
  }
  if (!(heading_step_deg <= 180.0 && heading_noise_deg <= 180.0)) {
    return fail("heading_step_deg and heading_noise_deg must be at most 180");
  }
  if (!(margin_min >= 0.0 && margin_max >= margin_min)) {
    return fail("margin_min/max must satisfy 0 <= margin_min <= margin_max");
  }
  if (!(reaction_delay_min >= 0 && reaction_delay_max >= reaction_delay_min)) {
    return fail("reaction_delay_min/max must satisfy 0 <= min <= max");
  }
  if (!(steer_extra >= 0.0)) return fail("steer_extra must be >= 0");
  if (!(release_extra >= 0.0)) return fail("release_extra must be >= 0");
  if (release_steps < 1) return fail("release_steps must be >= 1");
  if (!std::isfinite(speed)) return fail("speed must be finite");
  if (!(heading_step_deg > 0.0)) return fail("heading_step_deg must be > 0");
  if (!(max_deviation_deg >= 0.0 && max_deviation_deg <= 180.0)) {
    return fail("max_deviation_deg must lie in [0, 180]");
  }
  if (!(heading_noise_deg >= 0.0)) return fail("heading_noise_deg must be >= 0");
  return true;
}

ScriptedHuman::ScriptedHuman(GameConfig game, HumanConfig config)
    : game_(std::move(game)), config_(config) {
  std::string error;
  if (!game_.IsValid(&error) || !config_.IsValid(&error)) throw std::invalid_argument(error);
  Reset(0);
}

void ScriptedHuman::Reset(long long seed) {
  rng_.seed(StreamSeed(seed, 2));
  margin_ = std::uniform_real_distribution<double>(config_.margin_min, config_.margin_max)(rng_);
  delay_ = std::uniform_int_distribution<int>(config_.reaction_delay_min,
                                              config_.reaction_delay_max)(rng_);
  in_control_ = false;
  danger_count_ = 0;
  clear_count_ = 0;
  side_ = 0;
  has_previous_ = false;
}

double ScriptedHuman::PredictClearance(const Observation& s, const Eigen::Vector2d& v_o,
                                       const Eigen::Vector2d& u) const {
  const double lo_o = game_.obstacle_radius, hi_o = game_.arena_size - game_.obstacle_radius;
  double best = (s.agent - s.obstacle).norm();
  for (int k = 1; k <= config_.lookahead_steps; ++k) {
    Eigen::Vector2d a = s.agent + (k * game_.dt) * u;
    if (game_.clamp_agent_to_arena) a = a.cwiseMax(0.0).cwiseMin(game_.arena_size);
    const Eigen::Vector2d o = (s.obstacle + (k * game_.dt) * v_o).cwiseMax(lo_o).cwiseMin(hi_o);
    best = std::min(best, (a - o).norm());
  }
  return best - game_.touch_distance();
}

ScriptedHuman::Decision ScriptedHuman::Decide(const Observation& s,
                                              const Eigen::Vector2d& proposed_u, int /*t*/) {
  const Eigen::Vector2d v_o = has_previous_
                                  ? Eigen::Vector2d((s.obstacle - previous_obstacle_) / game_.dt)
                                  : Eigen::Vector2d::Zero();
  previous_obstacle_ = s.obstacle;
  has_previous_ = true;

  Decision decision;
  decision.clearance = PredictClearance(s, v_o, proposed_u);
  if (!in_control_) {
    danger_count_ = decision.clearance < margin_ ? danger_count_ + 1 : 0;
    if (danger_count_ > delay_) {
      in_control_ = true;
      clear_count_ = 0;
      side_ = 0;
    }
  } else {
    clear_count_ = decision.clearance >= margin_ + config_.release_extra ? clear_count_ + 1 : 0;
    if (clear_count_ >= config_.release_steps) {
      in_control_ = false;
      danger_count_ = 0;
    }
  }
  if (!in_control_) return decision;

  // Steer: smallest deviation from the goal direction that is predicted safe,
  // on the committed side first.
  const double speed = config_.speed > 0.0 ? config_.speed : game_.nominal_speed;
  const Eigen::Vector2d to_goal = game_.goal() - s.agent;
  const double goal_heading = std::atan2(to_goal.y(), to_goal.x());
  const double step = config_.heading_step_deg * std::numbers::pi / 180.0;
  const int k_max =
      static_cast<int>(std::floor(config_.max_deviation_deg / config_.heading_step_deg));
  auto heading_u = [&](double heading) {
    return Eigen::Vector2d(speed * std::cos(heading), speed * std::sin(heading));
  };
  const double required = margin_ + config_.steer_extra;
  double chosen = goal_heading;
  int chosen_side = 0;
  bool found = false;
  double best_clearance = -1e300;
  double best_heading = goal_heading;
  int best_side = 0;
  const int sides_first[2] = {side_ >= 0 ? 1 : -1, side_ >= 0 ? -1 : 1};
  for (int pass = 0; pass < 2 && !found; ++pass) {
    // Pass 0: the committed side (both sides when none is committed yet);
    // pass 1: the other side, only when the committed one has no safe heading.
    for (int k = 0; k <= k_max && !found; ++k) {
      for (int sign : sides_first) {
        if (side_ != 0 && ((pass == 0) != (sign == side_))) continue;
        if (k == 0 && sign < 0) continue;
        const double heading = goal_heading + sign * k * step;
        const double c = PredictClearance(s, v_o, heading_u(heading));
        if (c > best_clearance) {
          best_clearance = c;
          best_heading = heading;
          best_side = k == 0 ? 0 : sign;
        }
        if (c >= required) {
          chosen = heading;
          chosen_side = k == 0 ? 0 : sign;
          found = true;
          break;
        }
      }
    }
    if (side_ == 0) break;  // pass 0 already covered both sides
  }
  if (!found) {
    chosen = best_heading;
    chosen_side = best_side;
  }
  if (side_ == 0 && chosen_side != 0) side_ = chosen_side;
  if (config_.heading_noise_deg > 0.0) {
    std::normal_distribution<double> noise(0.0,
                                           config_.heading_noise_deg * std::numbers::pi / 180.0);
    chosen += noise(rng_);
  }
  decision.override = true;
  decision.u = heading_u(chosen);
  return decision;
}

}  // namespace assistopt::toy2d
