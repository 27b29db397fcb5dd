#include "robot/sim/person.h"

#include <cmath>
#include <stdexcept>

namespace assistopt::robot::sim {

bool PersonOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(push_force >= 0 && push_force <= 200))
    return fail("push_force = " + std::to_string(push_force) + " N is outside [0, 200]");
  if (!(push_duration > 2 * ramp && ramp > 0))
    return fail("push_duration must exceed 2 * ramp > 0");
  if (!(cooldown >= 0)) return fail("cooldown must be >= 0");
  if (!(splash_threshold > 0 && splash_threshold <= 1))
    return fail("splash_threshold = " + std::to_string(splash_threshold) + " is outside (0, 1]");
  if (!(force_high > force_low && force_low >= 0)) return fail("force band is empty");
  if (!(drop_fraction > 0 && drop_fraction <= 1))
    return fail("drop_fraction = " + std::to_string(drop_fraction) + " is outside (0, 1]");
  return true;
}

SimulatedPerson::SimulatedPerson(const PersonOptions& options) : options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PersonOptions: " + error);
}

void SimulatedPerson::Start(double t, Arm arm, const std::string& reason,
                            const Eigen::Vector3d& dir) {
  events_.push_back({t, t + options_.push_duration, arm, reason, dir.normalized()});
}

void SimulatedPerson::Update(const PersonView& v) {
  if (!options_.enabled || v.dropped) return;
  const double t = v.time;
  if (!events_.empty() && t < events_.back().end + options_.cooldown) return;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (v.grasp_slip_fraction > options_.drop_fraction) {
    // Scrubbing: relieve the sponge (left hand off the dish); otherwise support the dish.
    if (v.phase == WashPhase::kScrub && v.sponge_force > options_.force_low) {
      Start(t, Arm::kLeft, "drop", v.dish_rotation.col(2));
    } else {
      Start(t, Arm::kRight, "drop", up);
    }
    return;
  }
  if (v.phase == WashPhase::kRinse && v.faucet_on) {
    if (v.recent_splash > options_.splash_threshold) {
      Eigen::Vector3d dir = -v.right_tool_velocity;
      dir.z() = 0;
      if (dir.norm() < 0.02)
        dir = up;
      else
        dir = dir.normalized() + 0.5 * up;
      Start(t, Arm::kRight, "splash", dir);
      return;
    }
    if (v.water_time > options_.unrinsed_after &&
        t - last_unrinsed_check_ > options_.unrinsed_interval) {
      last_unrinsed_check_ = t;
      int worst = 0;
      for (int q = 1; q < 4; ++q) {
        if (v.quadrant_coverage[q] < v.quadrant_coverage[worst]) worst = q;
      }
      if (v.quadrant_coverage[worst] < options_.unrinsed_coverage) {
        const Eigen::Vector3d local(((worst & 1) ? 0.5 : -0.5) * v.dish_half.x(),
                                    ((worst & 2) ? 0.5 : -0.5) * v.dish_half.y(), 0);
        Eigen::Vector3d dir = v.spout - (v.dish_center + v.dish_rotation * local);
        dir.z() = 0;
        if (dir.norm() > 1e-6) {
          Start(t, Arm::kRight, "unrinsed", dir);
          return;
        }
      }
    }
  }
  if (v.phase == WashPhase::kScrub) {
    const Eigen::Vector3d normal = v.dish_rotation.col(2);
    if (v.sponge_force > options_.force_high) {
      if (hard_since_ < 0) hard_since_ = t;
      if (t - hard_since_ >= options_.too_hard_time) {
        Start(t, Arm::kLeft, "too_hard", normal);
        hard_since_ = -1;
        return;
      }
    } else {
      hard_since_ = -1;
    }
    if (v.sponge_gap < options_.hover_distance && v.sponge_force < options_.force_low) {
      if (light_since_ < 0) light_since_ = t;
      if (t - light_since_ >= options_.too_light_time) {
        Start(t, Arm::kLeft, "too_light", -normal);
        light_since_ = -1;
        return;
      }
    } else {
      light_since_ = -1;
    }
  }
}

Eigen::Vector3d SimulatedPerson::Force(Arm arm, double t) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (auto it = events_.rbegin(); it != events_.rend(); ++it) {
    if (it->end < t - 5.0) break;
    if (it->arm != arm || t < it->begin || t > it->end) continue;
    const double r = options_.ramp;
    double s = 1.0;
    if (t < it->begin + r) s = 0.5 - 0.5 * std::cos(M_PI * (t - it->begin) / r);
    if (t > it->end - r) s = 0.5 - 0.5 * std::cos(M_PI * (it->end - t) / r);
    f += options_.push_force * s * it->direction;
  }
  return f;
}

bool SimulatedPerson::Active(double t0, double t1) const {
  for (const AssistEvent& e : events_) {
    if (e.begin < t1 && e.end > t0) return true;
  }
  return false;
}

}  // namespace assistopt::robot::sim
