#include "robot/sim/person.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/message.h"
#include "robot/sim/dish_surface.h"

namespace assistopt::robot::sim {
namespace {

Eigen::Vector3d RotVec(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

Eigen::Vector3d Clip(const Eigen::Vector3d& v, double bound) {
  const double n = v.norm();
  return n > bound ? Eigen::Vector3d(v * (bound / n)) : v;
}

// Raised cosine from 0 at s = 0 to 1 at s = 1.
double Rise(double s) { return 0.5 - 0.5 * std::cos(M_PI * std::clamp(s, 0.0, 1.0)); }

// The rotation that makes the dish's normal vertical again (smallest rotation).
Eigen::Matrix3d Leveling(const Eigen::Matrix3d& dish) {
  Eigen::Vector3d n = dish.col(2);
  if (n.z() < 0) n = -n;
  return Eigen::Quaterniond::FromTwoVectors(n, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

bool PersonOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  // > 0: a person who cannot push still took hold and counted as assisting (0.46 of the steps
  // with max_force 0 or stiffness 0: hostile input, 2026-12-24); `enabled: false` is no person.
  if (!(max_force > 0 && max_force <= 60))
    return fail("max_force = " + core::NumberText(max_force) +
                " N is outside (0, 60] (one human hand)");
  // Durations and lengths a person's habits can have: .inf and 1e308 ran, and made a person who
  // never lets go (release), never steps in again (cooldown) or never judges (too_hard_time).
  const std::pair<const char*, double> seconds[] = {{"onset", onset},
                                                    {"release", release},
                                                    {"min_hold", min_hold},
                                                    {"timeout", timeout},
                                                    {"cooldown", cooldown},
                                                    {"ramp", ramp},
                                                    {"unrinsed_after", unrinsed_after},
                                                    {"unrinsed_full_time", unrinsed_full_time},
                                                    {"too_hard_time", too_hard_time},
                                                    {"too_light_time", too_light_time},
                                                    {"drop_time", drop_time}};
  for (const auto& [name, v] : seconds)
    if (!(v >= 0 && v <= 600))
      return fail(std::string(name) + " = " + core::NumberText(v) + " s is outside [0, 600]");
  const std::pair<const char*, double> metres[] = {
      {"unrinsed_shift", unrinsed_shift}, {"contact_gap", contact_gap},
      {"press_intent", press_intent},     {"lift_gap", lift_gap},
      {"drop_lift", drop_lift},           {"relieve", relieve},
      {"force_gain", force_gain}};
  for (const auto& [name, v] : metres)
    if (!(std::abs(v) <= 1))
      return fail(std::string(name) + " = " + core::NumberText(v) + " is outside [-1, 1] (m)");
  if (!(dirt_pull <= 60))
    return fail("dirt_pull = " + core::NumberText(dirt_pull) + " N is above 60 (one human hand)");
  if (!(max_moment >= 0 && max_moment <= 10))
    return fail("max_moment = " + core::NumberText(max_moment) + " N*m is outside [0, 10]");
  // 1e6 bounds them far above a person's hand (1500 N/m), below where the hold's force
  // overflows (inf and 1e308 ran to completion: hostile input).
  if (!(stiffness >= 0 && damping >= 0 && rot_stiffness >= 0 && rot_damping >= 0 &&
        stiffness <= 1e6 && damping <= 1e6 && rot_stiffness <= 1e6 && rot_damping <= 1e6))
    return fail("stiffness, damping, rot_stiffness and rot_damping must lie in [0, 1e6]");
  if (!(stiffness > 0))
    return fail("stiffness = 0 N/m: the person's hold would pull with no force");
  if (!(onset > 0 && release > 0)) return fail("onset and release must be > 0");
  if (!(min_hold >= onset && timeout >= min_hold))
    return fail("need onset = " + core::NumberText(onset) + " <= min_hold = " +
                core::NumberText(min_hold) + " <= timeout = " + core::NumberText(timeout));
  if (!(push_force >= 0 && push_force <= 200))
    return fail("push_force = " + core::NumberText(push_force) + " N is outside [0, 200]");
  if (!(ramp > 0)) return fail("ramp = " + core::NumberText(ramp) + " must be > 0");
  if (!(splash_threshold > 0 && splash_threshold <= 1))
    return fail("splash_threshold = " + core::NumberText(splash_threshold) + " is outside (0, 1]");
  if (!(splash_resolved >= 0 && splash_resolved <= splash_threshold))
    return fail("splash_resolved = " + core::NumberText(splash_resolved) +
                " is outside [0, splash_threshold]");
  if (!(unrinsed_region > 0 && unrinsed_region < 1))
    return fail("unrinsed_region = " + core::NumberText(unrinsed_region) + " is outside (0, 1)");
  if (!(unrinsed_after >= 0 && unrinsed_full_time > 0 && unrinsed_shift >= 0 &&
        unrinsed_tilt >= 0 && unrinsed_tilt < 1)) {
    return fail("unrinsed_after, unrinsed_shift >= 0, unrinsed_full_time > 0, tilt in [0, 1)");
  }
  if (!(force_high > force_low && force_low >= 0))
    return fail("force band [" + core::NumberText(force_low) + ", " + core::NumberText(force_high) +
                "] is empty");
  if (!(force_target > force_low && force_target < force_high))
    return fail("force_target = " + core::NumberText(force_target) +
                " N is outside the force band");
  if (!(force_gain > 0 && too_hard_time >= 0 && too_light_time >= 0 && contact_gap > 0 &&
        dirt_pull >= 0)) {
    return fail("force_gain, contact_gap > 0; too_hard_time, too_light_time, dirt_pull >= 0");
  }
  if (!(press_settle >= 0 && press_settle <= 5))
    return fail("press_settle = " + core::NumberText(press_settle) + " s is outside [0, 5]");
  if (!(rule_gap >= 0 && rule_gap <= 1))
    return fail("rule_gap = " + core::NumberText(rule_gap) + " s is outside [0, 1]");
  if (!(lift_gap >= press_intent))
    return fail("lift_gap = " + core::NumberText(lift_gap) +
                " m is below press_intent = " + core::NumberText(press_intent));
  if (!(drop_load > 0 && drop_load <= 1))
    return fail("drop_load = " + core::NumberText(drop_load) + " is outside (0, 1]");
  if (!(drop_time >= 0 && drop_slip_rate > 0 && drop_lift >= 0 && relieve >= 0))
    return fail("drop_time, drop_lift, relieve >= 0 and drop_slip_rate > 0");
  return true;
}

DryRegion LargestDryRegion(const DishSurface& s) {
  const int n = s.grid();
  std::vector<int> label(n * n, -1), stack;
  DryRegion best;
  int outline = 0, best_cells = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) outline += s.InOutline(i, j);
  }
  if (outline == 0) return best;
  for (int start = 0; start < n * n; ++start) {
    const int si = start / n, sj = start % n;
    if (label[start] >= 0 || !s.InOutline(si, sj) || s.Wet(si, sj)) continue;
    int cells = 0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    stack.assign(1, start);
    label[start] = start;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int i = c / n, j = c % n;
      ++cells;
      sum += s.CellCenter(i, j);
      const int ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
      for (int k = 0; k < 4; ++k) {
        if (ni[k] < 0 || ni[k] >= n || nj[k] < 0 || nj[k] >= n) continue;
        const int q = ni[k] * n + nj[k];
        if (label[q] >= 0 || !s.InOutline(ni[k], nj[k]) || s.Wet(ni[k], nj[k])) continue;
        label[q] = start;
        stack.push_back(q);
      }
    }
    if (cells > best_cells) {
      best_cells = cells;
      best.center = sum / cells;
    }
  }
  best.share = static_cast<double>(best_cells) / outline;
  return best;
}

SimulatedPerson::SimulatedPerson(const PersonOptions& options) : options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PersonOptions: " + error);
}

void SimulatedPerson::AddPush(const AssistEvent& e) {
  AssistEvent s = e;
  if (s.direction.norm() > 0) s.direction.normalize();
  scripted_.push_back(s);
  events_.push_back(s);
}

// Whether one of the rules fires now (its timers run at every view).
bool SimulatedPerson::Trigger(const PersonView& v) {
  const PersonOptions& o = options_;
  const double t = v.time;
  // Whether `cond` has held for `need` s, forgiving interruptions of up to `gap` s (0: it
  // must hold at every view). `since`: when it began; `last`: the last view it held.
  auto held = [t](bool cond, double* since, double* last, double need, double gap) {
    if (!cond) {
      if (*since >= 0 && t - *last > gap + 1e-9) *since = -1;
      return false;
    }
    if (*since < 0) *since = t;
    *last = t;
    return t - *since >= need - 1e-9;
  };
  const bool loaded = held(v.grasp_load > o.drop_load, &load_since_, &load_last_, o.drop_time, 0.0);
  if (loaded || v.slip_rate > o.drop_slip_rate) {
    Take(v, "drop");
    return true;
  }
  if (v.phase == WashPhase::kRinse && v.faucet_on) {
    if (v.recent_splash > o.splash_threshold) {
      Take(v, "splash");
      return true;
    }
    const double allowed = std::max(o.unrinsed_region, 1.0 - v.water_time / o.unrinsed_full_time);
    if (v.water_time > o.unrinsed_after && v.dry.share > allowed) {
      Take(v, "unrinsed");
      return true;
    }
  }
  if (v.phase == WashPhase::kScrub) {
    // The pressure rules judge the press, not each contact: interruptions of up to
    // rule_gap do not reset their timers.
    if (held(v.sponge_force > o.force_high, &hard_since_, &hard_last_, o.too_hard_time,
             o.rule_gap)) {
      Take(v, "too_hard");
      wary_of_ = "too_hard";
      return true;
    }
    const bool means_to_press = v.commanded_gap < o.press_intent;
    if (o.wary && !wary_of_.empty() && means_to_press && v.sponge_gap < o.contact_gap) {
      Take(v, wary_of_);  // brace against the last mistake at once,
      hold_.bracing = true;
      hold_.offset = wary_offset_;  // as hard as the last correction ended
      return true;
    }
    const bool settled =
        held(means_to_press, &intent_since_, &intent_last_, o.press_settle, o.rule_gap);
    const bool light = settled && v.sponge_gap < o.contact_gap && v.sponge_force < o.force_low;
    if (held(light, &light_since_, &light_last_, o.too_light_time, o.rule_gap)) {
      Take(v, "too_light");
      wary_of_ = "too_light";
      return true;
    }
  }
  return false;
}

void SimulatedPerson::Take(const PersonView& v, const std::string& reason) {
  hold_ = Hold();
  hold_.active = true;
  hold_.reason = reason;
  hold_.begin = v.time;
  hold_.start_dry_share = v.dry.share;
  const int r = static_cast<int>(Arm::kRight), l = static_cast<int>(Arm::kLeft);
  if (reason == "splash" || reason == "unrinsed" || reason == "drop") {
    hold_.target[r].on = true;
    hold_.target[r].pose = v.tool[r];  // hold the hand where it is: damps the sway
  }
  if (reason == "too_hard" || reason == "too_light" ||
      (reason == "drop" && v.phase == WashPhase::kScrub && v.sponge_force > 0)) {
    Target& s = hold_.target[l];
    s.on = true;
    s.normal_only = true;
    s.pose = v.tool[l];
    s.normal = v.dish_rotation.col(2);
  }
  if (reason == "drop") {
    hold_.target[r].pose.translation().z() += options_.drop_lift;
    hold_.offset = options_.relieve;
  }
  for (int a = 0; a < 2; ++a) {
    if (!hold_.target[a].on) continue;
    AssistEvent e;
    e.begin = v.time;
    e.arm = static_cast<Arm>(a);
    e.reason = reason;
    hold_.event[a] = static_cast<int>(events_.size());
    events_.push_back(e);
  }
  Retarget(v);
}

// The corrective target for the current view (the person adjusts as the scene changes).
void SimulatedPerson::Retarget(const PersonView& v) {
  const PersonOptions& o = options_;
  const int r = static_cast<int>(Arm::kRight), l = static_cast<int>(Arm::kLeft);
  Target& right = hold_.target[r];
  if (hold_.reason == "splash" || hold_.reason == "drop") {
    // Level the dish: the hand's orientation with the dish's tilt taken out.
    right.pose.linear() = Leveling(v.dish_rotation) * v.tool[r].linear();
  } else if (hold_.reason == "unrinsed") {
    const Eigen::Vector3d dry =
        v.dish_center + v.dish_rotation * Eigen::Vector3d(v.dry.center.x(), v.dry.center.y(), 0);
    Eigen::Vector3d to_stream = v.spout - dry;
    to_stream.z() = 0;
    const Eigen::Vector3d shift = Clip(to_stream, o.unrinsed_shift);
    right.pose.translation().head<2>() = v.tool[r].translation().head<2>() + shift.head<2>();
    // Level, then tilt so that the dry side goes downhill from the stream.
    Eigen::Matrix3d rot = Leveling(v.dish_rotation);
    if (to_stream.norm() > 1e-3) {
      const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(-to_stream.normalized());
      rot = Eigen::AngleAxisd(o.unrinsed_tilt, axis).toRotationMatrix() * rot;
    }
    right.pose.linear() = rot * v.tool[r].linear();
  }
  Target& left = hold_.target[l];
  if (!left.on) return;
  left.normal = v.dish_rotation.col(2);
  left.lateral.setZero();
  if (hold_.reason == "too_hard" || hold_.reason == "too_light") {
    // Feel the pressure and move the target along the normal until it is right. The
    // target is re-anchored at the hand at every look, so the push along the normal is
    // K * offset, an integral of the force error: anchored at the take pose (as at
    // first), a too_light hold taken while the sponge was still 2 cm above the dish
    // spent its whole offset on the robot's own descent and pressed with ~10 N.
    left.pose.translation() = v.tool[l].translation();
    hold_.offset += o.force_gain * (v.sponge_force - o.force_target) * 0.1;
    hold_.offset = std::clamp(hold_.offset, -0.03, 0.04);
    if (hold_.reason == "too_light" && v.has_dirt) {
      const Eigen::Vector3d dirt =
          v.dish_center +
          v.dish_rotation * Eigen::Vector3d(v.dirt_center.x(), v.dirt_center.y(), 0);
      Eigen::Vector3d d = dirt - v.tool[l].translation();
      d -= d.dot(left.normal) * left.normal;
      left.lateral = Clip(o.stiffness * d, o.dirt_pull);
    }
  }
}

bool SimulatedPerson::Resolved(const PersonView& v) const {
  const PersonOptions& o = options_;
  const std::string& r = hold_.reason;
  if (r == "splash") return v.recent_splash < o.splash_resolved;
  if (r == "unrinsed") {
    return !v.faucet_on || v.dry.share < 0.5 * hold_.start_dry_share ||
           v.dry.share < 0.5 * o.unrinsed_region;
  }
  if (r == "too_hard") {
    // Kept through the press, like too_light: letting go while the robot still commands
    // its deep press only lets it press too hard again (the first version let go once the
    // force was below 0.8 force_high, and the taught scrubs were as hard as the
    // uncorrected ones). Over when the robot lifts, or the sponge is nearly off the dish.
    // A brace (wary) is kept until the lift: its force is low because it works.
    return v.commanded_gap > o.lift_gap || (!hold_.bracing && v.sponge_force < o.force_low);
  }
  if (r == "too_light") {
    // Kept until the robot lifts (the person presses through the press), unless too hard.
    return v.sponge_force > o.force_high || v.commanded_gap > o.lift_gap;
  }
  if (r == "drop") return v.grasp_load < o.drop_load && v.slip_rate < 0.2 * o.drop_slip_rate;
  return true;
}

void SimulatedPerson::Let(double t) {
  hold_.released = t;
  if (hold_.reason == "too_hard" || hold_.reason == "too_light") wary_offset_ = hold_.offset;
  for (int a = 0; a < 2; ++a) {
    if (hold_.event[a] >= 0) events_[hold_.event[a]].end = t + options_.release;
  }
  last_release_end_ = t + options_.release;
}

void SimulatedPerson::Update(const PersonView& v) {
  if (!options_.enabled) return;
  const double t = v.time;
  if (hold_.active) {
    if (hold_.released >= 0) {  // releasing
      if (t >= hold_.released + options_.release) hold_.active = false;
      return;
    }
    const double held = t - hold_.begin;
    if (v.dropped || held >= options_.timeout || (held >= options_.min_hold && Resolved(v))) {
      Let(t);
      return;
    }
    Retarget(v);
    return;
  }
  if (v.dropped || t < last_release_end_ + options_.cooldown) {
    hard_since_ = light_since_ = load_since_ = intent_since_ = -1;
    return;
  }
  Trigger(v);
}

double SimulatedPerson::Scale(double t) const {
  if (!hold_.active || t < hold_.begin) return 0;
  double s = Rise((t - hold_.begin) / options_.onset);
  if (hold_.released >= 0) s *= 1 - Rise((t - hold_.released) / options_.release);
  return s;
}

Wrench SimulatedPerson::Guide(Arm arm, double t, const Eigen::Isometry3d& tool,
                              const Eigen::Vector3d& v, const Eigen::Vector3d& w) const {
  const PersonOptions& o = options_;
  Wrench out;
  const Target& g = hold_.target[static_cast<int>(arm)];
  const double s = Scale(t);
  if (g.on && s > 0) {
    Eigen::Vector3d f, m = Eigen::Vector3d::Zero();
    if (g.normal_only) {
      const double h = g.normal.dot(g.pose.translation() - tool.translation()) + hold_.offset;
      f = (o.stiffness * h - o.damping * g.normal.dot(v)) * g.normal + g.lateral;
    } else {
      f = o.stiffness * (g.pose.translation() - tool.translation()) - o.damping * v;
      m = o.rot_stiffness * RotVec(g.pose.linear() * tool.linear().transpose()) - o.rot_damping * w;
    }
    out.force = Clip(s * f, o.max_force);
    out.moment = Clip(s * m, o.max_moment);
  }
  for (auto it = scripted_.rbegin(); it != scripted_.rend(); ++it) {
    if (it->arm != arm || t < it->begin || t > it->end) continue;
    const double up = Rise((t - it->begin) / o.ramp), down = Rise((it->end - t) / o.ramp);
    out.force += o.push_force * std::min(up, down) * it->direction;
  }
  return out;
}

bool SimulatedPerson::Active(double t0, double t1) const {
  for (const AssistEvent& e : events_) {
    if (e.begin < t1 && e.end > t0) return true;
  }
  return false;
}

}  // namespace assistopt::robot::sim
