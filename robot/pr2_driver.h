// The seam between the washing task and a PR2: the simulator (sim/sim_pr2.h) and
// ROS 1 (robot/ros/) implement the same interface, so the task runs unchanged.
//
// The safety contract. Every public call is non-virtual and checks, for every backend,
// before or after the protected backend hook, so no backend can skip it:
//  - CommandArm sends a target only when it can prove it safe: the arm's joint state is
//    present, fresh (<= state_timeout old on the driver clock) and finite, the target
//    and duration are finite, min_duration <= duration <= max_duration. Then the
//    target is clamped to the joint position limits (continuous joints unwrapped next
//    to the measured angle, so a turn is never longer than pi) and to the velocity
//    limits, |q_sent - q_now| <= v_max * duration (q_now clamped into the limits), and
//    checked once more before the backend sees it. Anything else is a refusal: nothing
//    is sent, CommandReport::accepted is false and `error` names what and why. The
//    backend may refuse too (the ROS safe stop, a failed publish); that also comes back
//    as accepted = false. CommandArm never throws for bad input: a refused command
//    leaves the controller holding the end point of the last accepted one (the PR2's
//    JointTrajectoryActionController does that), which is the safe state, whereas an
//    exception would unwind a 2 Hz loop mid-motion and leave the caller guessing.
//  - ReadJointState, GetObjectBox and GetCameraImage refuse data with no stamp or older
//    than state_timeout / box_timeout / image_timeout on the driver clock (the message
//    names the age), and malformed data: non-finite joint values, a non-finite box or
//    one whose quaternion is not unit length, an image whose rgb size is not w * h * 3.
//  - SetFaucet and SetGripper return false with the reason when the request was not
//    carried out (e.g. the hand is not at the faucet handle); a false is a toggle that
//    did not happen and callers must report it, not treat it as done.
// Every refusal and failure is counted in counts(). One thread calls a driver (the
// control loop); the counts are not synchronised.
//
// Continuous joints (forearm_roll, wrist_roll): JointState::position holds the
// accumulated, unwrapped angle, as the real PR2's /joint_states does (its transmissions
// report the actuator's accumulated position; turning the wrist twice reads 4 pi, not
// 0). So an angle past pi reads past pi. CommandArm unwraps a target to the
// representative nearest the measured angle, as the PR2's JointTrajectoryActionController
// does with its first point (angles::shortest_angular_distance), so a target of -3.1
// from 3.1 turns 0.08 rad forwards, not 6.2 rad back.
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

// How many /joint_states a backend with a history keeps (4 s at 100 Hz).
inline constexpr int kJointStateHistory = 400;
// Most efforts a 2 Hz step may keep from that stream (RinseOptions::effort_samples, the
// trials' effort_samples.csv, the labeller's SampleRule): every state of a 0.5 s period.
inline constexpr int kMaxEffortSamples = 50;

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
  double state_timeout = 0.5;  // s: older joint states are refused (reads and commands)
  double min_duration = 0.05;  // s: shortest accepted command duration
  // s: longest accepted command duration. One point of a 2 Hz stream lasts 0.5 s, and
  // ros::Duration holds int32 seconds, so a far longer duration is a caller's bug.
  double max_duration = 60.0;
  double box_timeout = 1.0;    // s: older object boxes are refused (= RosConfig object)
  double image_timeout = 2.0;  // s: older camera images are refused (= RosConfig camera)
  // rad: a measured revolute angle further than this outside its limits refuses the
  // command. The limits are the URDF's hard stops, so such a reading is a mis-mapped
  // joint or a lost calibration, not an arm the person pushed.
  double limit_margin = 0.05;
  bool IsValid(std::string* error) const;
};

// rad: CommandArm refuses an accumulated continuous-joint angle beyond this
// (~160,000 turns; a double still resolves 1e-10 rad there, so unwrapping is exact).
inline constexpr double kMaxAccumulatedAngle = 1e6;

// What CommandArm did with a target.
struct CommandReport {
  bool accepted = false;               // the backend took the command; false: nothing was sent
  std::string error;                   // when refused: what refused (driver or backend) and why
  ArmVector sent = ArmVector::Zero();  // the target sent, after clamping (when accepted)
  bool position_clamped = false;
  bool velocity_clamped = false;
};

// How often the checks bit, since construction.
struct DriverCounts {
  long long commands_sent = 0;
  long long commands_refused = 0;  // by the driver's checks or by the backend
  long long commands_clamped = 0;  // sent, but position- or velocity-clamped
  long long reads_refused = 0;     // joint state, box or image refused (stale, malformed)
  long long faucet_failures = 0;   // SetFaucet returned false
  long long gripper_failures = 0;  // SetGripper returned false
};

class Pr2Driver {
 public:
  Pr2Driver(const Pr2Model& model, const DriverOptions& options);
  virtual ~Pr2Driver() = default;
  Pr2Driver(const Pr2Driver&) = delete;
  Pr2Driver& operator=(const Pr2Driver&) = delete;

  const Pr2Model& model() const { return model_; }
  const DriverOptions& driver_options() const { return options_; }
  const DriverCounts& counts() const { return counts_; }

  // Latest joint state; false (and a message) when none arrived, it is older than
  // state_timeout on the driver clock, or a value is not finite.
  bool ReadJointState(JointState* state, std::string* error = nullptr);
  // Every joint state received after `since` (driver clock, exclusive) and not after
  // Now(), oldest first: the ~100 Hz /joint_states stream between two 2 Hz steps, as far
  // back as the backend keeps it (SimPr2 and RosPr2Driver: kJointStateHistory states, the
  // last 4 s; a backend without a history gives the latest state when it is newer). The
  // labeller reads it to date a push inside a step (robot/washing/labeller.h). False, with
  // the state's stamp and field, when one of them is not finite (none is dropped silently);
  // a window with no state is not an error (empty).
  bool ReadJointStatesSince(double since, std::vector<JointState>* states,
                            std::string* error = nullptr);
  // Joint-position command for one arm, reached over `duration` seconds (a 2 Hz stream
  // sends one every 0.5 s; a new one replaces the rest of the old one). Checked and
  // clamped as in the contract above; a refusal sends nothing and never throws.
  CommandReport CommandArm(Arm arm, const ArmVector& target, double duration);
  // Latest recognised box; false when none, older than box_timeout or malformed.
  bool GetObjectBox(ObjectBox* box, std::string* error = nullptr);
  // Latest camera image; false when none, older than image_timeout or malformed.
  bool GetCameraImage(RgbImage* image, std::string* error = nullptr);
  // False (and the reason) when the faucet did not end up in the requested state.
  bool SetFaucet(bool on, std::string* error = nullptr);
  // False (and the reason) when the request could not be carried out.
  bool SetGripper(Arm arm, bool open, std::string* error = nullptr);
  // Driver clock in seconds.
  virtual double Now() const = 0;
  // Lets `seconds` pass: sleeps on the robot, steps the physics in the simulator.
  virtual void Wait(double seconds) = 0;

 protected:
  // Backend hooks, called only by the public wrappers above. `error` is never null;
  // a false return must say why there.
  virtual JointState LatestJointState() = 0;
  // The states of ReadJointStatesSince, unchecked; the default has no history.
  virtual std::vector<JointState> JointStatesSince(double since);
  // Gets a target that passed every check; returns false when the backend could not
  // or would not send it.
  virtual bool SendArmCommand(Arm arm, const ArmVector& target, double duration,
                              std::string* error) = 0;
  // Told of each command the driver's own checks refused (the backend never saw it),
  // so that a backend can count or log it. Commands the backend refused are not repeated.
  virtual void OnCommandRefused(Arm /*arm*/, const std::string& /*reason*/) {}
  virtual bool ReadObjectBox(ObjectBox* box, std::string* error) = 0;
  virtual bool ReadCameraImage(RgbImage* image, std::string* error) = 0;
  virtual bool WriteFaucet(bool on, std::string* error) = 0;
  virtual bool WriteGripper(Arm arm, bool open, std::string* error) = 0;

 private:
  // Checks for CommandArm before clamping; false with the reason.
  bool CheckCommand(Arm arm, const ArmVector& target, double duration, const JointState& state,
                    std::string* error) const;
  CommandReport Refuse(Arm arm, const std::string& reason, bool tell_backend);

  const Pr2Model& model_;
  DriverOptions options_;
  DriverCounts counts_;
};

// Pure clamping used by CommandArm (exposed for tests). Expects finite inputs and
// duration > 0: unwraps continuous joints next to `current`, clamps into the position
// limits, then limits the step from `current` (clamped into the limits) to
// v_max * duration. Sets sent and the two clamped flags; accepted stays false.
CommandReport ClampArmCommand(const Pr2Model& model, Arm arm, const ArmVector& current,
                              const ArmVector& target, double duration);

// Whether `stamp` is present and at most `timeout` old at `now`; otherwise false and
// "<what> is 0.73 s old (timeout 0.5 s)" or "no <what> received yet".
bool CheckStamp(const std::string& what, double stamp, double now, double timeout,
                std::string* error);

}  // namespace assistopt::robot
