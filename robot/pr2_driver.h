// The seam between the washing task and a PR2: the simulator (sim/sim_pr2.h) and
// ROS 1 (robot/ros/) implement the same interface, so the task runs unchanged.
//
// Public calls are non-virtual and enforce the contract for every backend:
//  - CommandArm clamps the target to the joint position limits (continuous joints
//    unwrapped next to the current angle) and to the velocity limits,
//    |q_target - q_now| <= v_max * duration, before the backend sees it;
//  - ReadJointState refuses a state whose stamp is older than state_timeout.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "robot/camera_model.h"
#include "robot/pr2_model.h"

namespace assistopt::robot {

using JointVector = Eigen::Matrix<double, kNumArmJoints, 1>;  // right 0..6, left 7..13

// The 14 arm joints of /joint_states, picked out by name.
struct JointState {
  JointVector position = JointVector::Zero();  // rad
  JointVector velocity = JointVector::Zero();  // rad/s
  JointVector effort = JointVector::Zero();    // N*m, estimated joint torque (measured_effort_)
  double stamp = -1.0;                         // s, driver clock; < 0: never received
  ArmVector arm_position(Arm arm) const {
    return position.segment<kArmDof>(7 * static_cast<int>(arm));
  }
  ArmVector arm_effort(Arm arm) const { return effort.segment<kArmDof>(7 * static_cast<int>(arm)); }
};

// The object's bounding box, s_obj (10 numbers, the order of core::Layout::Washing()):
// centre position xyz (m, base_footprint), orientation quaternion (w, x, y, z), size
// (depth along the box x, width along y, height along z; m).
struct ObjectBox {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double stamp = -1.0;
  std::array<double, 10> ToArray() const;
};

// 8-bit RGB, row-major, top-left first, with the camera that took it (camera_info +
// the optical frame's tf in base_footprint at capture time), so a pixel can become a ray.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
  CameraModel camera;        // intrinsics.width/height == width/height when known
  double stamp = -1.0;       // s, driver clock at capture; < 0: unknown
};

struct DriverOptions {
  double state_timeout = 0.5;  // s: ReadJointState refuses older states
  double min_duration = 0.05;  // s: shortest accepted command duration
  bool IsValid(std::string* error) const;
};

// What CommandArm did to a target.
struct CommandReport {
  ArmVector sent = ArmVector::Zero();  // after clamping
  bool position_clamped = false;
  bool velocity_clamped = false;
};

class Pr2Driver {
 public:
  Pr2Driver(const Pr2Model& model, const DriverOptions& options);
  virtual ~Pr2Driver() = default;
  Pr2Driver(const Pr2Driver&) = delete;
  Pr2Driver& operator=(const Pr2Driver&) = delete;

  const Pr2Model& model() const { return model_; }
  const DriverOptions& driver_options() const { return options_; }

  // Latest joint state; false (and a message) when none arrived or it is older than
  // state_timeout on the driver clock.
  bool ReadJointState(JointState* state, std::string* error = nullptr);
  // Joint-position command for one arm, reached over `duration` seconds (a 2 Hz stream
  // sends one every 0.5 s; a new one replaces the rest of the old one). Clamped first.
  // Throws std::invalid_argument on a non-finite target or duration < min_duration.
  CommandReport CommandArm(Arm arm, const ArmVector& target, double duration);

  virtual bool GetObjectBox(ObjectBox* box, std::string* error = nullptr) = 0;
  virtual bool GetCameraImage(RgbImage* image, std::string* error = nullptr) = 0;
  // Returns false when the request could not be carried out (e.g. hand not at the handle).
  virtual bool SetFaucet(bool on) = 0;
  virtual bool SetGripper(Arm arm, bool open) = 0;
  // Driver clock in seconds.
  virtual double Now() const = 0;
  // Lets `seconds` pass: sleeps on the robot, steps the physics in the simulator.
  virtual void Wait(double seconds) = 0;

 protected:
  virtual JointState LatestJointState() = 0;
  virtual void SendArmCommand(Arm arm, const ArmVector& target, double duration) = 0;

 private:
  const Pr2Model& model_;
  DriverOptions options_;
};

// Pure function used by CommandArm (exposed for tests and for the ROS backend).
CommandReport ClampArmCommand(const Pr2Model& model, Arm arm, const ArmVector& current,
                              const ArmVector& target, double duration);

}  // namespace assistopt::robot
