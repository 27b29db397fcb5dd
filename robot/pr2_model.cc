#include "robot/pr2_model.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/message.h"

namespace assistopt::robot {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

JointLimits MakeLimits(Arm arm) {
  JointLimits l;
  const double reflect = arm == Arm::kRight ? -1.0 : 1.0;
  // pan: reflect*pi/4 -+ 1.5; roll: reflect*1.55 -+ 2.35 (shoulder.urdf.xacro).
  l.lower << reflect * kPi / 4 - 1.5, -0.5236, reflect * 1.55 - 2.35, -2.3213, -kInf, -2.18, -kInf;
  l.upper << reflect * kPi / 4 + 1.5, 1.3963, reflect * 1.55 + 2.35, 0.0, kInf, 0.0, kInf;
  l.velocity << 2.088, 2.082, 3.27, 3.3, 3.6, 3.078, 3.6;
  l.effort << 30, 30, 30, 30, 30, 10, 10;
  l.continuous = {false, false, false, false, true, false, true};
  return l;
}

std::vector<Pr2Model::LinkMass> MakeLinks(Arm arm) {
  using V = Eigen::Vector3d;
  const bool right = arm == Arm::kRight;
  return {
      {0, 25.799322, V(-0.001201, 0.024513, -0.098231)},  // shoulder_pan_link
      {1, 2.74988, V(0.02195, -0.02664, -0.03127)},       // shoulder_lift_link
      {2, 0.1, V::Zero()},                                // upper_arm_roll_link (dummy)
      {2, 6.01769, right ? V(0.21398, -0.01621, -0.00020) : V(0.21405, 0.01658, -0.00057)},
      {3, 1.90327, V(0.01014, 0.00032, -0.01211)},   // elbow_flex_link
      {4, 0.1, V::Zero()},                           // forearm_roll_link (dummy)
      {4, 2.57968, V(0.18791, -0.00017, -0.00912)},  // forearm_link
      {5, 0.61402, V(-0.00157, 0.0, -0.00075)},      // wrist_flex_link
      {6, 0.1, V::Zero()},                           // wrist_roll_link (dummy)
      {6, 0.58007, V(0.06623, 0.00053, -0.00119)},   // gripper_palm_link
      // Fingers, finger tips, motor slider/screw, accelerometer (0.45453 kg) lumped at
      // palm x = 0.0903 (fingers start at palm_to_finger_x = 0.07691); this lump reproduces
      // the verified q = 0 gravity torques of notes 1.6 to 0.01 N*m.
      {6, 0.45453, V(0.0903, 0.0, 0.0)},
  };
}
}  // namespace

const char* ArmName(Arm arm) { return arm == Arm::kRight ? "right" : "left"; }
char ArmPrefix(Arm arm) { return arm == Arm::kRight ? 'r' : 'l'; }

const std::array<const char*, kArmDof>& JointBaseNames() {
  static const std::array<const char*, kArmDof> names = {
      "shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex",
      "forearm_roll", "wrist_flex",    "wrist_roll"};
  return names;
}

std::string JointName(Arm arm, int joint) {
  if (joint < 0 || joint >= kArmDof) {
    throw std::out_of_range("JointName: joint index " + std::to_string(joint) + " not in [0, 7)");
  }
  return std::string(1, ArmPrefix(arm)) + "_" + JointBaseNames()[joint] + "_joint";
}

bool Pr2ModelOptions::IsValid(std::string* error) const {
  if (!(torso_lift >= 0.0 && torso_lift <= 0.33)) {
    if (error) *error = "torso_lift = " + core::NumberText(torso_lift) + " m is outside [0, 0.33]";
    return false;
  }
  if (!(gravity >= 0.0 && gravity < 100.0)) {
    if (error) *error = "gravity = " + core::NumberText(gravity) + " is outside [0, 100)";
    return false;
  }
  return true;
}

Pr2Model::Pr2Model(const Pr2ModelOptions& options) : options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("Pr2ModelOptions: " + error);
  limits_ = {MakeLimits(Arm::kRight), MakeLimits(Arm::kLeft)};
  links_ = {MakeLinks(Arm::kRight), MakeLinks(Arm::kLeft)};
}

PidGains Pr2Model::Gains() {
  PidGains g;
  g.p << 2400, 1200, 1000, 700, 300, 300, 300;
  g.i << 800, 700, 600, 450, 300, 300, 300;
  g.d << 18, 10, 6, 4, 6, 4, 4;
  g.i_clamp << 4, 4, 4, 4, 2, 2, 2;
  return g;
}

Eigen::Vector3d Pr2Model::JointOrigin(Arm arm, int joint) {
  switch (joint) {
    case 0:
      return {0.0, arm == Arm::kRight ? -0.188 : 0.188, 0.0};
    case 1:
      return {0.1, 0.0, 0.0};
    case 3:
      return {0.4, 0.0, 0.0};
    case 5:
      return {0.321, 0.0, 0.0};
    default:
      return Eigen::Vector3d::Zero();
  }
}

Eigen::Vector3d Pr2Model::JointAxis(int joint) {
  switch (joint) {
    case 0:
      return Eigen::Vector3d::UnitZ();
    case 1:
    case 3:
    case 5:
      return Eigen::Vector3d::UnitY();
    default:
      return Eigen::Vector3d::UnitX();
  }
}

Eigen::Vector3d Pr2Model::TorsoOrigin() const {
  // base_footprint -> base_link (z 0.051) -> torso_lift_link (-0.05, 0, 0.739675 + lift).
  return {-0.05, 0.0, 0.051 + 0.739675 + options_.torso_lift};
}

std::vector<Eigen::Isometry3d> Pr2Model::JointFrames(Arm arm, const ArmVector& q) const {
  std::vector<Eigen::Isometry3d> frames;
  frames.reserve(kArmDof + 1);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = TorsoOrigin();
  for (int i = 0; i < kArmDof; ++i) {
    t.translate(JointOrigin(arm, i));
    t.rotate(Eigen::AngleAxisd(q[i], JointAxis(i)));
    frames.push_back(t);
  }
  t.translate(Eigen::Vector3d(kToolOffset, 0, 0));
  frames.push_back(t);
  return frames;
}

Eigen::Isometry3d Pr2Model::ForwardKinematics(Arm arm, const ArmVector& q) const {
  return JointFrames(arm, q).back();
}

ArmJacobian Pr2Model::Jacobian(Arm arm, const ArmVector& q) const {
  const auto frames = JointFrames(arm, q);
  const Eigen::Vector3d p = frames.back().translation();
  ArmJacobian j;
  for (int i = 0; i < kArmDof; ++i) {
    const Eigen::Vector3d a = frames[i].linear() * JointAxis(i);
    j.block<3, 1>(0, i) = a.cross(p - frames[i].translation());
    j.block<3, 1>(3, i) = a;
  }
  return j;
}

ArmVector Pr2Model::GravityTorques(Arm arm, const ArmVector& q, const Payload& payload) const {
  const auto frames = JointFrames(arm, q);
  const Eigen::Vector3d g(0, 0, -options_.gravity);
  ArmVector tau = ArmVector::Zero();
  auto add_mass = [&](int link_joint, double mass, const Eigen::Vector3d& com_world) {
    const Eigen::Vector3d f = mass * g;
    for (int i = 0; i <= link_joint; ++i) {
      const Eigen::Vector3d a = frames[i].linear() * JointAxis(i);
      tau[i] -= a.cross(com_world - frames[i].translation()).dot(f);
    }
  };
  for (const LinkMass& l : links_[static_cast<int>(arm)])
    add_mass(l.joint, l.mass, frames[l.joint] * l.com);
  if (payload.mass > 0) add_mass(kArmDof - 1, payload.mass, frames.back() * payload.com);
  return tau;
}

ArmVector Pr2Model::WrenchTorques(Arm arm, const ArmVector& q, const Eigen::Vector3d& force,
                                  const Eigen::Vector3d& torque) const {
  Eigen::Matrix<double, 6, 1> w;
  w << force, torque;
  return -Jacobian(arm, q).transpose() * w;
}

ArmVector Pr2Model::Wrap(Arm arm, const ArmVector& q) const {
  ArmVector out = q;
  for (int i = 0; i < kArmDof; ++i) {
    if (limits(arm).continuous[i]) out[i] = std::remainder(q[i], 2 * kPi);
  }
  return out;
}

ArmVector Pr2Model::UnwrapNear(Arm arm, const ArmVector& q, const ArmVector& reference) const {
  ArmVector out = q;
  for (int i = 0; i < kArmDof; ++i) {
    if (limits(arm).continuous[i])
      out[i] = reference[i] + std::remainder(q[i] - reference[i], 2 * kPi);
  }
  return out;
}

ArmVector Pr2Model::ClampPosition(Arm arm, const ArmVector& q) const {
  return q.cwiseMax(limits(arm).lower).cwiseMin(limits(arm).upper);
}

bool Pr2Model::WithinLimits(Arm arm, const ArmVector& q, double tolerance) const {
  for (int i = 0; i < kArmDof; ++i) {
    if (!std::isfinite(q[i])) return false;
    if (q[i] < limits(arm).lower[i] - tolerance || q[i] > limits(arm).upper[i] + tolerance)
      return false;
  }
  return true;
}

}  // namespace assistopt::robot
