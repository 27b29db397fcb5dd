// PR2 arm model from the pr2_description numbers (docs/pr2_interface.md sec. 1.4-1.6):
// both 7-DOF arms, forward kinematics of {r,l}_gripper_tool_frame in
// base_footprint, the geometric Jacobian, gravity torques, limits and
// continuous-joint wrapping. The torso height is fixed per model.
//
// FK: T_tool(q) = T_base->shoulder(torso) * prod_i [Trans(o_i) * Rot(a_i, q_i)] * Trans(0.18, 0,
// 0), with joint origins o_i and axes a_i from pr2.urdf.xacro (all rpy = 0). Jacobian: column i =
// [a_i x (p_tool - p_i); a_i] in base_footprint (linear; angular). Gravity: tau_g(q) = -sum_links
// J_com,link(q)^T m_link g, g = (0, 0, -9.81): the torque the joints must supply to hold the arm
// still (MuJoCo's qfrc_bias convention).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace assistopt::robot {

enum class Arm { kRight = 0, kLeft = 1 };
inline constexpr int kArmDof = 7;
inline constexpr int kNumArmJoints = 14;  // right 0..6, then left 7..13

using ArmVector = Eigen::Matrix<double, kArmDof, 1>;
using ArmJacobian = Eigen::Matrix<double, 6, kArmDof>;

const char* ArmName(Arm arm);  // "right" / "left"
char ArmPrefix(Arm arm);       // 'r' / 'l'
// "shoulder_pan", ..., "wrist_roll" (controller order).
const std::array<const char*, kArmDof>& JointBaseNames();
// "r_shoulder_pan_joint", ... as in /joint_states.
std::string JointName(Arm arm, int joint);

struct JointLimits {
  ArmVector lower;                         // rad; -inf for continuous joints
  ArmVector upper;                         // rad; +inf for continuous joints
  ArmVector velocity;                      // rad/s (0.6 * hardware limit, VELOCITY_LIMIT_SCALE)
  ArmVector effort;                        // N*m
  std::array<bool, kArmDof> continuous{};  // forearm_roll, wrist_roll
};

// PID gains of the JointTrajectoryActionController (pr2_arm_controllers.yaml).
struct PidGains {
  ArmVector p, i, d, i_clamp;
};

// A point mass rigidly attached to the tool frame (e.g. a held dish).
struct Payload {
  double mass = 0.0;                              // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // in the tool frame, m
};

struct Pr2ModelOptions {
  double torso_lift = 0.0;  // m, torso_lift_joint, in [0, 0.33]
  double gravity = 9.81;    // m/s^2
  bool IsValid(std::string* error) const;
};

class Pr2Model {
 public:
  // Throws std::invalid_argument naming the bad option.
  explicit Pr2Model(const Pr2ModelOptions& options = {});

  const Pr2ModelOptions& options() const { return options_; }
  const JointLimits& limits(Arm arm) const { return limits_[static_cast<int>(arm)]; }
  static PidGains Gains();

  // Pose of {r,l}_gripper_tool_frame in base_footprint.
  Eigen::Isometry3d ForwardKinematics(Arm arm, const ArmVector& q) const;
  // Frames after each joint (joint i's frame, origin on its axis), and the tool frame last.
  std::vector<Eigen::Isometry3d> JointFrames(Arm arm, const ArmVector& q) const;
  // Geometric Jacobian of the tool point; rows 0-2 linear, 3-5 angular, base frame.
  ArmJacobian Jacobian(Arm arm, const ArmVector& q) const;
  // Holding torque against gravity of the arm links (+ optional payload), N*m.
  ArmVector GravityTorques(Arm arm, const ArmVector& q, const Payload& payload = {}) const;
  // Joint torque that balances a wrench (force, torque about the tool point; base frame)
  // applied by the environment at the tool: tau = -J^T [f; m]. (Notes sec. 1.6 sign:
  // a 10 N upward reaction at q = 0 gives +9.01 on the lift joint, i.e. J^T F.)
  ArmVector WrenchTorques(Arm arm, const ArmVector& q, const Eigen::Vector3d& force,
                          const Eigen::Vector3d& torque = Eigen::Vector3d::Zero()) const;

  // Wraps continuous joints into (-pi, pi]; others unchanged.
  ArmVector Wrap(Arm arm, const ArmVector& q) const;
  // Wraps continuous joints to the representative closest to `reference`.
  ArmVector UnwrapNear(Arm arm, const ArmVector& q, const ArmVector& reference) const;
  // Clamps revolute joints into [lower, upper].
  ArmVector ClampPosition(Arm arm, const ArmVector& q) const;
  bool WithinLimits(Arm arm, const ArmVector& q, double tolerance = 1e-9) const;

  // Link masses and centres of mass in each joint's child frame (used by the MJCF scene).
  struct LinkMass {
    int joint;            // the link moves with this joint (0..6)
    double mass;          // kg
    Eigen::Vector3d com;  // in the joint frame, m
  };
  const std::vector<LinkMass>& link_masses(Arm arm) const { return links_[static_cast<int>(arm)]; }
  // Origin of joint i relative to joint i-1's frame (i = 0: relative to torso_lift_link).
  static Eigen::Vector3d JointOrigin(Arm arm, int joint);
  static Eigen::Vector3d JointAxis(int joint);
  static constexpr double kToolOffset = 0.18;  // wrist roll -> gripper_tool_frame, m
  // torso_lift_link origin in base_footprint for the model's torso height.
  Eigen::Vector3d TorsoOrigin() const;

 private:
  Pr2ModelOptions options_;
  std::array<JointLimits, 2> limits_;
  std::array<std::vector<LinkMass>, 2> links_;
};

}  // namespace assistopt::robot
