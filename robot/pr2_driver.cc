#include "robot/pr2_driver.h"

#include <cmath>
#include <stdexcept>

namespace assistopt::robot {

std::array<double, 10> ObjectBox::ToArray() const {
  const Eigen::Quaterniond q = orientation.normalized();
  return {position.x(), position.y(), position.z(), q.w(),    q.x(),
          q.y(),        q.z(),        size.x(),     size.y(), size.z()};
}

bool DriverOptions::IsValid(std::string* error) const {
  if (!(state_timeout > 0)) {
    if (error) *error = "state_timeout = " + std::to_string(state_timeout) + " s must be > 0";
    return false;
  }
  if (!(min_duration > 0)) {
    if (error) *error = "min_duration = " + std::to_string(min_duration) + " s must be > 0";
    return false;
  }
  return true;
}

Pr2Driver::Pr2Driver(const Pr2Model& model, const DriverOptions& options)
    : model_(model), options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("DriverOptions: " + error);
}

bool Pr2Driver::ReadJointState(JointState* state, std::string* error) {
  JointState s = LatestJointState();
  const double now = Now();
  if (s.stamp < 0) {
    if (error) *error = "no joint state received yet";
    return false;
  }
  if (now - s.stamp > options_.state_timeout) {
    if (error) {
      *error = "joint state is " + std::to_string(now - s.stamp) + " s old (timeout " +
               std::to_string(options_.state_timeout) + " s)";
    }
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

CommandReport Pr2Driver::CommandArm(Arm arm, const ArmVector& target, double duration) {
  if (!target.allFinite())
    throw std::invalid_argument(std::string("CommandArm(") + ArmName(arm) +
                                "): target is not finite");
  if (!(duration >= options_.min_duration) || !std::isfinite(duration)) {
    throw std::invalid_argument(std::string("CommandArm(") + ArmName(arm) + "): duration " +
                                std::to_string(duration) + " s is below min_duration " +
                                std::to_string(options_.min_duration) + " s");
  }
  const JointState s = LatestJointState();
  const ArmVector current = s.stamp >= 0 ? s.arm_position(arm) : model_.ClampPosition(arm, target);
  CommandReport r = ClampArmCommand(model_, arm, current, target, duration);
  SendArmCommand(arm, r.sent, duration);
  return r;
}

}  // namespace assistopt::robot
