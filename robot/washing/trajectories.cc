#include "robot/washing/trajectories.h"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "core/message.h"
#include "core/random.h"

namespace assistopt::robot::washing {
namespace {

Eigen::Isometry3d Pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = p;
  t.linear() = r;
  return t;
}

// Shared 2 Hz loop state: IK per arm, recording.
// An IK solution this close to its target is still sent (m, rad).
constexpr double kNearPosition = 0.02, kNearOrientation = 0.15;

class Recorder {
 public:
  Recorder(Pr2Driver& driver, const WashingHooks& hooks, int steps, int frames, int effort_samples,
           const std::string& task, const std::string& object, unsigned long long seed,
           double ik_warm_start_weight)
      : driver_(driver),
        ik_warm_start_weight_(ik_warm_start_weight),
        hooks_(hooks),
        layout_(core::Layout::Washing()),
        frames_(frames),
        steps_(steps),
        effort_samples_(effort_samples) {
    std::string error;
    if (!driver_.ReadJointState(&state_, &error)) throw std::runtime_error("washing: " + error);
    if (!driver_.GetObjectBox(&box_, &error)) throw std::runtime_error("washing: " + error);
    last_[0] = state_.arm_position(Arm::kRight);
    last_[1] = state_.arm_position(Arm::kLeft);
    sent_ = state_.position;
    record_.start_position = state_.position;
    record_.start_effort = state_.effort;
    record_.start_box = box_.ToArray();
    record_.episode.x.resize(steps, layout_.dim());
    if (effort_samples_ > 1) record_.sampled_effort.resize(steps, 14 * effort_samples_);
    if (hooks_.assistance_wrench) record_.person_wrench.resize(steps, 2);
    held_ = state_;
    record_.episode.task = task;
    record_.episode.object = object;
    record_.episode.seed = static_cast<long long>(seed);
    t_prev_ = driver_.Now();
  }

  const JointState& state() const { return state_; }
  const ObjectBox& box() const { return box_; }
  const ArmVector& last(Arm arm) const { return last_[static_cast<int>(arm)]; }

  // IK for a tool target (warm start at the last solution) and command it.
  void Command(Arm arm, const Eigen::Isometry3d& target, double period, unsigned long long seed) {
    const int a = static_cast<int>(arm);
    // A tracked target stays on the warm start's branch: no random restarts when the
    // branch prior is on (a restart that succeeds lands on another branch: a 1-2 rad jump
    // of the rolls between two 2 Hz targets); an unreachable target holds the last one.
    const IkResult r = SolveIk(driver_.model(), arm, target, last_[a],
                               {.max_restarts = ik_warm_start_weight_ > 0 ? 0 : 2,
                                .warm_start_weight = ik_warm_start_weight_,
                                .seed = seed});
    record_.ik_seconds += r.seconds;
    if (!r.ok()) ++record_.ik_failures;
    // A target just out of reach (a joint at its limit) is approached as far as the branch
    // allows; one far off is not followed (the last target holds).
    if (r.ok() || (r.position_error <= kNearPosition && r.orientation_error <= kNearOrientation))
      last_[a] = r.q;
    ArmVector q = last_[a];
    if (explore_ && arm == explore_arm_) {
      for (int j = 0; j < kArmDof; ++j)
        offset_[j] = explore_rho_ * offset_[j] + explore_scale_ * explore_->Normal(0.0, 1.0);
      q += offset_;
    }
    CommandJoints(arm, q, period);
  }
  // Exploration noise on `arm`'s commands (RinseOptions::explore_std); std 0: none.
  void Explore(Arm arm, double std, double rho, unsigned long long seed) {
    if (!(std > 0)) return;
    explore_.emplace(seed * 7919 + 17);
    explore_arm_ = arm;
    explore_rho_ = rho;
    explore_scale_ = std * std::sqrt(1.0 - rho * rho);
    offset_.setZero();
  }
  void CommandJoints(Arm arm, const ArmVector& q, double period) {
    const CommandReport rep = driver_.CommandArm(arm, q, period);
    if (!rep.accepted) {
      // Nothing was sent: the arm holds its last target, which stays in sent_. The
      // episode goes on (the next period may be fine) and reports the count.
      ++record_.refused_commands;
      record_.last_refusal = rep.error;
      return;
    }
    sent_.segment<kArmDof>(7 * static_cast<int>(arm)) = rep.sent;
    if (rep.position_clamped || rep.velocity_clamped) ++record_.clamped_commands;
  }

  // Waits one period and records row k.
  void Record(int k, double period) {
    driver_.Wait(period);
    std::string error;
    if (!driver_.ReadJointState(&state_, &error))
      throw std::runtime_error("washing: step " + std::to_string(k) + ": " + error);
    if (!driver_.GetObjectBox(&box_, &error))
      throw std::runtime_error("washing: step " + std::to_string(k) + ": " + error);
    const double now = driver_.Now();
    auto row = record_.episode.x.row(k);
    row.segment(layout_.s_robot().begin, 14) = state_.effort.transpose();
    const auto b = box_.ToArray();
    for (int i = 0; i < 10; ++i) row[layout_.s_obj().begin + i] = b[i];
    row.segment(layout_.u().begin, 14) = state_.position.transpose();
    row[layout_.p_index()] =
        hooks_.assistance ? std::clamp(hooks_.assistance(t_prev_, now), 0.0, 1.0) : 0.0;
    record_.times.push_back(now);
    record_.commands.push_back(sent_);
    if (effort_samples_ > 1) RecordSamples(k, now);
    if (hooks_.assistance_wrench)
      record_.person_wrench.row(k) = hooks_.assistance_wrench(t_prev_, now).transpose();
    t_prev_ = now;
    const int every = std::max(1, steps_ / std::max(1, frames_ - 1));
    if (frames_ > 0 && (k % every == 0 || k == steps_ - 1)) {
      RgbImage img;
      if (driver_.GetCameraImage(&img, nullptr)) {
        record_.frames.push_back(std::move(img));
        record_.frame_steps.push_back(k);
      }
    }
  }

  EpisodeRecord& record() { return record_; }

 private:
  // The efforts at t_prev + i (now - t_prev) / K, i = 1..K, of the /joint_states stream
  // in (t_prev, now]: each the latest state stamped at or before its instant (a zero-order
  // hold, as a subscriber sees it; the last state before the window when none is newer).
  // Sample K is the step's own state.
  void RecordSamples(int k, double now) {
    std::vector<JointState> window;
    std::string error;
    if (!driver_.ReadJointStatesSince(t_prev_, &window, &error))
      throw std::runtime_error("washing: step " + std::to_string(k) + ": " + error);
    window.push_back(state_);
    size_t next = 0;
    for (int i = 1; i <= effort_samples_; ++i) {
      const double at =
          i == effort_samples_ ? now : t_prev_ + i * (now - t_prev_) / effort_samples_;
      while (next < window.size() && window[next].stamp <= at + 1e-6) held_ = window[next++];
      record_.sampled_effort.row(k).segment(14 * (i - 1), 14) = held_.effort.transpose();
    }
    held_ = state_;
  }

  Pr2Driver& driver_;
  std::optional<core::Rng> explore_;  // exploration noise (Explore), its own stream
  Arm explore_arm_ = Arm::kRight;
  double explore_rho_ = 0.0, explore_scale_ = 0.0;
  ArmVector offset_ = ArmVector::Zero();
  double ik_warm_start_weight_;
  const WashingHooks& hooks_;
  core::Layout layout_;
  int frames_, steps_, effort_samples_;
  JointState state_;
  JointState held_;  // the latest stream state before the sample being recorded
  ObjectBox box_;
  ArmVector last_[2];
  JointVector sent_;  // latest target sent to each arm (what the labeller may explain)
  EpisodeRecord record_;
  double t_prev_ = 0;
};

// "completed" only when every command was taken.
std::string Outcome(const EpisodeRecord& r) {
  return r.refused_commands > 0 ? "commands_refused" : "completed";
}

}  // namespace

FaucetPlan PlanFaucet(const Pr2Model& model, const ArmVector& rest, const SinkGeometry& sink,
                      int steps, int move_steps, const IkOptions& ik) {
  FaucetPlan plan;
  // Short rinses (tests) shrink the move; 2 * (2 move + 4) steps are needed.
  const int m = std::clamp((steps - 8) / 4, 1, std::max(1, move_steps));
  const int off_start = steps - (2 * m + 4);
  plan.on_step = m + 1;
  plan.off_step = off_start + m + 1;
  const Eigen::Matrix3d level = Eigen::Matrix3d::Identity();
  const Eigen::Isometry3d at = Pose(sink.handle, level);
  const Eigen::Isometry3d near = Pose(sink.handle + Eigen::Vector3d(-0.06, 0, 0.02), level);
  IkOptions o = ik;
  o.seed = ik.seed * 1000 + 500;
  const IkResult near_ik = SolveIk(model, Arm::kLeft, near, rest, o);
  o.seed += 1;
  const IkResult at_ik = SolveIk(model, Arm::kLeft, at, near_ik.q, o);
  plan.ik_failures = (near_ik.ok() ? 0 : 1) + (at_ik.ok() ? 0 : 1);
  const ArmVector& q_near = near_ik.q;
  const ArmVector& q_at = at_ik.q;
  plan.targets.assign(steps, rest);
  auto visit = [&](int base) {  // rest -> near (m steps), at x2, near, near -> rest (m steps)
    auto put = [&](int k, const ArmVector& q) {
      if (k >= 0 && k < steps) plan.targets[k] = q;
    };
    for (int i = 0; i < m; ++i) put(base + i, rest + (q_near - rest) * (i + 1.0) / m);
    put(base + m, q_at);
    put(base + m + 1, q_at);
    put(base + m + 2, q_near);
    for (int i = 0; i < m; ++i) put(base + m + 3 + i, q_near + (rest - q_near) * (i + 1.0) / m);
  };
  visit(0);
  visit(off_start);
  return plan;
}

Eigen::Isometry3d BoxPose(const ObjectBox& box) {
  return Pose(box.position, box.orientation.normalized().toRotationMatrix());
}

bool ExplorationIsValid(double std, double correlation, std::string* error) {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(std >= 0 && std <= 0.5))
    return fail("explore_std = " + core::NumberText(std) + " rad is outside [0, 0.5]");
  if (!(correlation >= 0 && correlation < 1))
    return fail("explore_correlation = " + core::NumberText(correlation) + " is outside [0, 1)");
  return true;
}

bool RinseOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (steps < 12)
    return fail("steps = " + std::to_string(steps) + " must be >= 12 (faucet on and off)");
  if (!(period > 0)) return fail("period = " + core::NumberText(period) + " s must be > 0");
  if (!(roll_min >= 0 && roll_max >= roll_min && roll_max < 1.5))
    return fail("roll range must satisfy 0 <= min <= max < 1.5");
  if (!(pitch_min >= 0 && pitch_max >= pitch_min && pitch_max < 1.5))
    return fail("pitch range must satisfy 0 <= min <= max < 1.5");
  if (!(freq_min > 0 && freq_max >= freq_min))
    return fail("frequency range must satisfy 0 < min <= max");
  if (!(noise >= 0 && sway_xy >= 0 && sway_fraction >= 0 && sway_fraction <= 1 &&
        below_spout > 0)) {
    return fail("noise, sway_xy >= 0, sway_fraction in [0, 1] and below_spout > 0");
  }
  if (approach_steps < 1) return fail("approach_steps must be >= 1");
  if (!(sway_fraction_min >= 0 && sway_fraction_min <= sway_fraction))
    return fail("sway_fraction_min = " + core::NumberText(sway_fraction_min) +
                " must be in [0, sway_fraction]");
  if (faucet_move_steps < 1)
    return fail("faucet_move_steps = " + std::to_string(faucet_move_steps) + " must be >= 1");
  if (effort_samples < 1 || effort_samples > kMaxEffortSamples)
    return fail("effort_samples = " + std::to_string(effort_samples) + " is outside [1, " +
                std::to_string(kMaxEffortSamples) + "]");
  return ExplorationIsValid(explore_std, explore_correlation, error);
}

bool ScrubOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (steps < 2) return fail("steps = " + std::to_string(steps) + " must be >= 2");
  if (approach_steps < 0 || approach_height < 0)
    return fail("approach_steps and approach_height must be >= 0");
  if (!(period > 0)) return fail("period = " + core::NumberText(period) + " s must be > 0");
  if (steps_per_point < 3)
    return fail("steps_per_point = " + std::to_string(steps_per_point) + " must be >= 3");
  if (!(press_min >= -0.02 && press_max >= press_min && press_max <= 0.05)) {
    return fail("press range [" + core::NumberText(press_min) + ", " + core::NumberText(press_max) +
                "] m is outside [-0.02, 0.05]");
  }
  if (!(press_spread >= 0 && press_spread <= 0.02))
    return fail("press_spread = " + core::NumberText(press_spread) + " m is outside [0, 0.02]");
  if (!(region > 0 && region <= 1))
    return fail("region = " + core::NumberText(region) + " is outside (0, 1]");
  if (!(hover >= 0 && slide_radius >= 0 && sponge_face > 0))
    return fail("hover, slide_radius >= 0, sponge_face > 0");
  if (effort_samples < 1 || effort_samples > kMaxEffortSamples)
    return fail("effort_samples = " + std::to_string(effort_samples) + " is outside [1, " +
                std::to_string(kMaxEffortSamples) + "]");
  return ExplorationIsValid(explore_std, explore_correlation, error);
}

EpisodeRecord RunRinse(Pr2Driver& driver, const SinkGeometry& sink, const RinseOptions& o,
                       const WashingHooks& hooks) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("RinseOptions: " + error);
  core::Rng rng(o.seed);
  Recorder rec(driver, hooks, o.steps, o.frames, o.effort_samples, "rinse", o.object, o.seed,
               o.ik_warm_start_weight);
  rec.Explore(Arm::kRight, o.explore_std, o.explore_correlation, o.seed);
  const Pr2Model& model = driver.model();
  if (hooks.on_phase) hooks.on_phase(WashPhase::kRinse);

  const Eigen::Isometry3d tool0 = model.ForwardKinematics(Arm::kRight, rec.last(Arm::kRight));
  const Eigen::Isometry3d box0 = BoxPose(rec.box());
  const Eigen::Isometry3d tool_to_box = tool0.inverse() * box0;
  const Eigen::Vector3d bx = box0.linear().col(0);
  const double sway_fraction = rng.Uniform(o.sway_fraction_min, o.sway_fraction);
  const double sway =
      o.sway_xy + sway_fraction * 0.5 * std::max(rec.box().size.x(), rec.box().size.y());
  const double yaw0 = std::atan2(bx.y(), bx.x());
  const double ar = rng.Uniform(o.roll_min, o.roll_max), ap = rng.Uniform(o.pitch_min, o.pitch_max);
  const double fr = rng.Uniform(o.freq_min, o.freq_max), fp = rng.Uniform(o.freq_min, o.freq_max);
  const double fx = rng.Uniform(o.freq_min, o.freq_max), fy = rng.Uniform(o.freq_min, o.freq_max);
  const double phr = rng.Uniform(0, 2 * M_PI), php = rng.Uniform(0, 2 * M_PI);
  const double phx = rng.Uniform(0, 2 * M_PI), phy = rng.Uniform(0, 2 * M_PI);

  const int n = o.steps;
  const FaucetPlan faucet_plan =
      PlanFaucet(model, rec.last(Arm::kLeft), sink, n, o.faucet_move_steps,
                 {.max_restarts = 2, .warm_start_weight = o.ik_warm_start_weight, .seed = o.seed});
  rec.record().ik_failures += faucet_plan.ik_failures;
  bool faucet_on = false, water_ran = false;
  auto faucet = [&](bool on) {
    std::string why;
    const bool done = driver.SetFaucet(on, &why);
    if (!done) {
      ++rec.record().faucet_failures;
      rec.record().last_refusal = why;
    }
    return done;
  };
  for (int k = 0; k < n; ++k) {
    const double t = k * o.period;
    // Right hand: approach, then sway under the stream.
    const double blend = std::min(1.0, (k + 1.0) / o.approach_steps);
    const double roll = blend * (ar * std::sin(2 * M_PI * fr * t + phr) + rng.Normal(0, o.noise));
    const double pitch = blend * (ap * std::sin(2 * M_PI * fp * t + php) + rng.Normal(0, o.noise));
    const Eigen::Vector3d under = sink.spout - Eigen::Vector3d(0, 0, o.below_spout) +
                                  sway * Eigen::Vector3d(std::sin(2 * M_PI * fx * t + phx),
                                                         std::sin(2 * M_PI * fy * t + phy), 0);
    const Eigen::Vector3d center = (1 - blend) * box0.translation() + blend * under;
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    rec.Command(Arm::kRight, Pose(center, r) * tool_to_box.inverse(), o.period, o.seed * 1000 + k);
    // Left hand: the fixed trajectory to the faucet handle, one 2 Hz target per step.
    rec.CommandJoints(Arm::kLeft, faucet_plan.targets[k], o.period);
    rec.Record(k, o.period);
    if ((k == faucet_plan.on_step || k == faucet_plan.on_step + 1) && !faucet_on && !water_ran)
      water_ran = faucet_on = faucet(true);
    if ((k == faucet_plan.off_step || k == faucet_plan.off_step + 1) && faucet_on)
      faucet_on = !faucet(false);
  }
  if (hooks.on_phase) hooks.on_phase(WashPhase::kIdle);
  EpisodeRecord out = std::move(rec.record());
  // A rinse whose water never ran, or was left running, did not happen as planned.
  out.episode.outcome = !water_ran || faucet_on ? "faucet_failed" : Outcome(out);
  out.episode.extra["period"] = core::NumberText(o.period);
  out.episode.extra["roll_amplitude"] = core::NumberText(ar);
  out.episode.extra["pitch_amplitude"] = core::NumberText(ap);
  out.episode.extra["sway_fraction"] = core::NumberText(sway_fraction);
  out.episode.extra["ik_failures"] = std::to_string(out.ik_failures);
  out.episode.extra["faucet_failures"] = std::to_string(out.faucet_failures);
  out.episode.extra["refused_commands"] = std::to_string(out.refused_commands);
  return out;
}

EpisodeRecord RunScrub(Pr2Driver& driver, const ScrubOptions& o, const WashingHooks& hooks) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("ScrubOptions: " + error);
  core::Rng rng(o.seed);
  Recorder rec(driver, hooks, o.steps, o.frames, o.effort_samples, "scrub", o.object, o.seed,
               o.ik_warm_start_weight);
  rec.Explore(Arm::kLeft, o.explore_std, o.explore_correlation, o.seed);
  if (hooks.on_phase) hooks.on_phase(WashPhase::kScrub);
  const ArmVector right_hold = rec.last(Arm::kRight);
  const ObjectBox b0 = rec.box();
  const Eigen::Isometry3d box_start = BoxPose(b0);
  const double d = b0.size.x(), w = b0.size.y(), h = b0.size.z();
  const double zs = std::min(h / 2, -h / 2 + o.floor_thickness);
  const Eigen::Matrix3d sponge_down =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();

  Eigen::Vector2d point(0, 0);
  const double press_center = rng.Uniform(o.press_min, o.press_max);
  double press = 0;
  for (int k = 0; k < o.steps; ++k) {
    // First approach_steps: above the first point at approach_height, so the sponge
    // does not sweep through the dish on the way from the rest pose.
    const bool approach = k < o.approach_steps;
    const int phase = approach ? 0 : (k - o.approach_steps) % o.steps_per_point;
    if (k == 0 || (!approach && phase == 0)) {
      // "randomly selected points on the opposite side of the upper surface"
      // Keep the sponge's footprint inside the rectangle (bowl walls).
      const double hx = std::max(0.0, o.region * d / 2 - o.sponge_half_extent);
      const double hy = std::max(0.0, o.region * w / 2 - o.sponge_half_extent);
      point << rng.Uniform(0.0, hx), rng.Uniform(-hy, hy);
      press = press_center + rng.Uniform(-o.press_spread, o.press_spread);
    }
    // Relative to the box recognised at the start: the right hand holds still, and
    // following the live box would ratchet (the press moves the dish, the next target
    // follows it down and presses harder).
    const Eigen::Isometry3d& box = box_start;
    Eigen::Vector3d local(point.x(), point.y(), zs);
    double offset = o.sponge_face + (approach ? o.approach_height : o.hover);
    if (!approach && phase > 0 && phase < o.steps_per_point - 1) {
      const double a = 2 * M_PI * (phase - 1) / std::max(1, o.steps_per_point - 2);
      local.x() += o.slide_radius * std::cos(a);
      local.y() += o.slide_radius * std::sin(a);
      offset = o.sponge_face - press;
    }
    const Eigen::Vector3d p = box * local + box.linear().col(2) * offset;
    rec.CommandJoints(Arm::kRight, right_hold, o.period);
    rec.Command(Arm::kLeft, Pose(p, box.linear() * sponge_down), o.period, o.seed * 1000 + k);
    rec.Record(k, o.period);
  }
  if (hooks.on_phase) hooks.on_phase(WashPhase::kIdle);
  EpisodeRecord out = std::move(rec.record());
  out.episode.outcome = Outcome(out);
  out.episode.extra["period"] = core::NumberText(o.period);
  out.episode.extra["ik_failures"] = std::to_string(out.ik_failures);
  out.episode.extra["refused_commands"] = std::to_string(out.refused_commands);
  out.episode.extra["press_center"] = core::NumberText(press_center);
  return out;
}

}  // namespace assistopt::robot::washing
