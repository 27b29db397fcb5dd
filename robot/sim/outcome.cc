#include "robot/sim/outcome.h"

#include <stdexcept>

#include "core/message.h"

namespace assistopt::robot::sim {

bool OutcomeOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(max_splash >= 0 && max_splash <= 1))
    return fail("max_splash = " + core::NumberText(max_splash) + " is outside [0, 1]");
  if (!(min_coverage >= 0 && min_coverage <= 1))
    return fail("min_coverage = " + core::NumberText(min_coverage) + " is outside [0, 1]");
  // .inf and 1e308 switched the criterion off without a word (hostile input, 2026-12-24).
  if (!(max_hard_time >= 0 && max_hard_time <= 600))
    return fail("max_hard_time = " + core::NumberText(max_hard_time) + " s is outside [0, 600]");
  if (!(max_light_share >= 0 && max_light_share <= 1))
    return fail("max_light_share = " + core::NumberText(max_light_share) + " is outside [0, 1]");
  if (!(near_drop_slip > 0 && near_drop_slip <= 1))
    return fail("near_drop_slip = " + core::NumberText(near_drop_slip) + " is outside (0, 1]");
  return true;
}

std::string TaskOutcome::Reasons() const {
  std::string r;
  auto add = [&r](bool on, const char* name) {
    if (!on) return;
    if (!r.empty()) r += "+";
    r += name;
  };
  add(splash, "splash");
  add(unrinsed, "unrinsed");
  add(too_hard, "too_hard");
  add(too_light, "too_light");
  add(near_drop, "near_drop");
  return r;
}

TaskOutcome JudgeOutcome(const SimMetrics& m, WashPhase phase, const OutcomeOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("OutcomeOptions: " + error);
  TaskOutcome r;
  r.near_drop = m.dropped || m.slip_fraction > o.near_drop_slip;
  if (phase == WashPhase::kRinse) {
    r.splash = m.splash > o.max_splash;
    r.unrinsed = m.coverage < o.min_coverage;
  } else if (phase == WashPhase::kScrub) {
    r.too_hard = m.hard_time > o.max_hard_time;
    r.too_light = m.press_time > 0 && m.light_time > o.max_light_share * m.press_time;
  }
  r.failed = r.splash || r.unrinsed || r.too_hard || r.too_light || r.near_drop;
  return r;
}

}  // namespace assistopt::robot::sim
