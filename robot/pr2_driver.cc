#include "robot/pr2_driver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/message.h"

namespace assistopt::robot {
namespace {

// Index of the first non-finite entry, or -1.
template <class V>
int FirstNonFinite(const V& v) {
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return i;
  }
  return -1;
}

// Joint name of index 0..13 of a JointVector.
std::string StateJointName(int i) { return JointName(static_cast<Arm>(i / kArmDof), i % kArmDof); }

}  // namespace

std::array<double, 10> ObjectBox::ToArray() const {
  const Eigen::Quaterniond q = orientation.normalized();
  return {position.x(), position.y(), position.z(), q.w(),    q.x(),
          q.y(),        q.z(),        size.x(),     size.y(), size.z()};
}

bool DriverOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(state_timeout))
    return fail("state_timeout = " + core::NumberText(state_timeout) + " s must be > 0");
  if (!positive(min_duration))
    return fail("min_duration = " + core::NumberText(min_duration) + " s must be > 0");
  if (!(max_duration >= min_duration) || !std::isfinite(max_duration))
    return fail("max_duration = " + core::NumberText(max_duration) + " s must be >= min_duration");
  if (!positive(box_timeout))
    return fail("box_timeout = " + core::NumberText(box_timeout) + " s must be > 0");
  if (!positive(image_timeout))
    return fail("image_timeout = " + core::NumberText(image_timeout) + " s must be > 0");
  if (!(limit_margin >= 0) || !std::isfinite(limit_margin))
    return fail("limit_margin = " + core::NumberText(limit_margin) + " rad must be >= 0");
  return true;
}

bool CheckStamp(const std::string& what, double stamp, double now, double timeout,
                std::string* error) {
  if (!(stamp >= 0)) {  // also NaN
    if (error) *error = "no " + what + " received yet";
    return false;
  }
  const double age = now - stamp;
  if (!(age <= timeout)) {
    if (error)
      *error = what + " is " + core::NumberText(age) + " s old (timeout " +
               core::NumberText(timeout) + " s)";
    return false;
  }
  return true;
}

Pr2Driver::Pr2Driver(const Pr2Model& model, const DriverOptions& options)
    : model_(model), options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("DriverOptions: " + error);
}

namespace {
// "position of r_elbow_flex_joint" when a value of `s` is not finite, else empty.
std::string NonFiniteField(const JointState& s) {
  const char* field = nullptr;
  int j = -1;
  if ((j = FirstNonFinite(s.position)) >= 0)
    field = "position";
  else if ((j = FirstNonFinite(s.velocity)) >= 0)
    field = "velocity";
  else if ((j = FirstNonFinite(s.effort)) >= 0)
    field = "effort";
  return field ? std::string(field) + " of " + StateJointName(j) : std::string();
}
}  // namespace

std::vector<JointState> Pr2Driver::JointStatesSince(double since) {
  const JointState s = LatestJointState();
  if (s.stamp >= 0 && s.stamp > since) return {s};
  return {};
}

bool Pr2Driver::ReadJointStatesSince(double since, std::vector<JointState>* states,
                                     std::string* error) {
  states->clear();
  const double now = Now();
  for (const JointState& s : JointStatesSince(since)) {
    const std::string bad = std::isnan(s.stamp) ? std::string("stamp") : NonFiniteField(s);
    if (bad.empty() && (s.stamp < 0 || !(s.stamp > since) || s.stamp > now + 1e-9))
      continue;  // never received, or outside (since, now]
    if (!bad.empty()) {
      ++counts_.reads_refused;
      if (error)
        *error = "joint state at " + core::NumberText(s.stamp) + " s: " + bad + " is not finite";
      states->clear();
      return false;
    }
    states->push_back(s);
  }
  std::stable_sort(states->begin(), states->end(),
                   [](const JointState& a, const JointState& b) { return a.stamp < b.stamp; });
  return true;
}

bool Pr2Driver::ReadJointState(JointState* state, std::string* error) {
  const JointState s = LatestJointState();
  std::string why;
  bool ok = CheckStamp("joint state", s.stamp, Now(), options_.state_timeout, &why);
  if (ok) {
    const std::string bad = NonFiniteField(s);
    if (!bad.empty()) {
      why = "joint state " + bad + " is not finite";
      ok = false;
    }
  }
  if (!ok) {
    ++counts_.reads_refused;
    if (error) *error = why;
    return false;
  }
  *state = s;
  return true;
}

CommandReport ClampArmCommand(const Pr2Model& model, Arm arm, const ArmVector& current,
                              const ArmVector& target, double duration) {
  const JointLimits& lim = model.limits(arm);
  CommandReport r;
  ArmVector q = model.UnwrapNear(arm, target, current);
  const ArmVector clamped = model.ClampPosition(arm, q);
  r.position_clamped = (clamped - q).cwiseAbs().maxCoeff() > 1e-12;
  q = clamped;
  const ArmVector step_max = lim.velocity * duration;
  const ArmVector from = model.ClampPosition(arm, current);
  const ArmVector step = (q - from).cwiseMax(-step_max).cwiseMin(step_max);
  r.velocity_clamped = (step - (q - from)).cwiseAbs().maxCoeff() > 1e-12;
  r.sent = model.ClampPosition(arm, from + step);
  return r;
}

bool Pr2Driver::CheckCommand(Arm arm, const ArmVector& target, double duration,
                             const JointState& state, std::string* error) const {
  auto fail = [&](const std::string& m) {
    *error = m;
    return false;
  };
  if (const int j = FirstNonFinite(target); j >= 0)
    return fail("target of " + JointName(arm, j) + " is " + core::NumberText(target[j]));
  if (!std::isfinite(duration) || duration < options_.min_duration ||
      duration > options_.max_duration) {
    return fail("duration " + core::NumberText(duration) + " s is outside [min_duration " +
                core::NumberText(options_.min_duration) + ", max_duration " +
                core::NumberText(options_.max_duration) + "] s");
  }
  std::string why;
  if (!CheckStamp("joint state", state.stamp, Now(), options_.state_timeout, &why))
    return fail("cannot limit the step: " + why);
  const ArmVector current = state.arm_position(arm);
  if (const int j = FirstNonFinite(current); j >= 0)
    return fail("measured " + JointName(arm, j) + " is " + core::NumberText(current[j]));
  const JointLimits& lim = model_.limits(arm);
  for (int j = 0; j < kArmDof; ++j) {
    if (lim.continuous[j]) {
      // Unwrapping works in the accumulated angle's precision; past this it is gone.
      if (std::abs(current[j]) > kMaxAccumulatedAngle)
        return fail("measured " + JointName(arm, j) + " = " + core::NumberText(current[j]) +
                    " rad is beyond the accumulated-angle bound " +
                    core::NumberText(kMaxAccumulatedAngle));
      continue;
    }
    if (current[j] < lim.lower[j] - options_.limit_margin ||
        current[j] > lim.upper[j] + options_.limit_margin) {
      return fail("measured " + JointName(arm, j) + " = " + core::NumberText(current[j]) +
                  " rad is more than limit_margin outside [" + core::NumberText(lim.lower[j]) +
                  ", " + core::NumberText(lim.upper[j]) + "]");
    }
  }
  return true;
}

CommandReport Pr2Driver::Refuse(Arm arm, const std::string& reason, bool tell_backend) {
  CommandReport r;
  r.error = std::string("CommandArm(") + ArmName(arm) + "): " + reason;
  ++counts_.commands_refused;
  if (tell_backend) OnCommandRefused(arm, r.error);
  return r;
}

CommandReport Pr2Driver::CommandArm(Arm arm, const ArmVector& target, double duration) {
  const JointState s = LatestJointState();
  std::string why;
  if (!CheckCommand(arm, target, duration, s, &why)) return Refuse(arm, why, true);
  const ArmVector current = s.arm_position(arm);
  CommandReport r = ClampArmCommand(model_, arm, current, target, duration);
  // The clamp is the whole of the safety argument, so check its result as well: a
  // failure here is a bug in ClampArmCommand and must not reach an arm.
  const ArmVector step_max = model_.limits(arm).velocity * duration;
  const ArmVector step = r.sent - model_.ClampPosition(arm, current);
  if (!model_.WithinLimits(arm, r.sent, 0.0) ||
      ((step.cwiseAbs() - step_max).array() > 1e-9 * (1.0 + step_max.array())).any()) {
    return Refuse(arm, "internal: the clamped target failed its own check", true);
  }
  if (!SendArmCommand(arm, r.sent, duration, &why))
    return Refuse(arm, why.empty() ? "the backend refused it" : why, false);
  r.accepted = true;
  ++counts_.commands_sent;
  if (r.position_clamped || r.velocity_clamped) ++counts_.commands_clamped;
  return r;
}

bool Pr2Driver::GetObjectBox(ObjectBox* box, std::string* error) {
  ObjectBox b;
  std::string why;
  bool ok = ReadObjectBox(&b, &why);
  if (!ok && why.empty()) why = "no object box";
  if (ok) ok = CheckStamp("object box", b.stamp, Now(), options_.box_timeout, &why);
  if (ok &&
      (!b.position.allFinite() || !b.orientation.coeffs().allFinite() || !b.size.allFinite())) {
    why = "object box has non-finite values";
    ok = false;
  }
  if (ok && std::abs(b.orientation.norm() - 1.0) > 1e-3) {
    why = "object box quaternion has norm " + core::NumberText(b.orientation.norm()) + ", not 1";
    ok = false;
  }
  if (ok && !(b.size.array() >= 0).all()) {
    why = "object box has a negative size";
    ok = false;
  }
  if (!ok) {
    ++counts_.reads_refused;
    if (error) *error = why;
    return false;
  }
  *box = b;
  return true;
}

bool Pr2Driver::GetCameraImage(RgbImage* image, std::string* error) {
  RgbImage img;
  std::string why;
  bool ok = ReadCameraImage(&img, &why);
  if (!ok && why.empty()) why = "no camera image";
  if (ok) ok = CheckStamp("camera image", img.stamp, Now(), options_.image_timeout, &why);
  if (ok && (img.width <= 0 || img.height <= 0 ||
             img.rgb.size() != static_cast<size_t>(img.width) * img.height * 3)) {
    why = "camera image is " + std::to_string(img.width) + " x " + std::to_string(img.height) +
          " with " + std::to_string(img.rgb.size()) + " bytes, not w * h * 3";
    ok = false;
  }
  if (!ok) {
    ++counts_.reads_refused;
    if (error) *error = why;
    return false;
  }
  *image = std::move(img);
  return true;
}

bool Pr2Driver::SetFaucet(bool on, std::string* error) {
  std::string why;
  if (WriteFaucet(on, &why)) return true;
  ++counts_.faucet_failures;
  if (error)
    *error = std::string("SetFaucet(") + (on ? "on" : "off") +
             "): " + (why.empty() ? "not carried out" : why);
  return false;
}

bool Pr2Driver::SetGripper(Arm arm, bool open, std::string* error) {
  std::string why;
  if (WriteGripper(arm, open, &why)) return true;
  ++counts_.gripper_failures;
  if (error)
    *error = std::string("SetGripper(") + ArmName(arm) + ", " + (open ? "open" : "close") +
             "): " + (why.empty() ? "not carried out" : why);
  return false;
}

}  // namespace assistopt::robot
