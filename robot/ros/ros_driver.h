// Pr2Driver over ROS 1 (roscpp): the robot's own topics, so the same washing task runs
// against the real PR2 or against the simulator node (assistopt_pr2_sim).
//
//  - state: /joint_states (sensor_msgs/JointState), the 14 arm joints picked by name
//    (JointStatePicker); effort = the robot's measured_effort_ (estimated torque, N m);
//    stamped on receipt with the driver clock, so a silent publisher goes stale;
//  - commands: /{r,l}_arm_controller/command (trajectory_msgs/JointTrajectory), header
//    stamp 0 ("start now"), the 7 joint names, one point with positions and
//    time_from_start = duration, after Pr2Driver::CommandArm clamped it; or, with
//    command_interface "action", the same trajectory as a control_msgs
//    FollowJointTrajectory goal (a new goal preempts the last; LastGoal() reports it);
//  - object box, camera image, faucet, gripper: the topics and types of RosTopics.
//
// Safe stop: a command is sent only while the joint state is fresh (state_timeout) and
// the arm's command topic has a subscriber (action: a connected server). Otherwise (or
// as soon as a read finds the state stale) the driver latches a stop with the reason
// (stop_reason()), sends nothing more (the PR2's controller holds the last trajectory's
// end point) and refuses further commands until ClearStop(). Each refusal comes back to
// the caller in CommandReport (accepted = false, error = "safe stop: <reason>"), and so
// does a failed publish (roscpp shut down, an invalid publisher, a serialisation error).
// Refusals by Pr2Driver's own checks (a stale state among them) are counted in
// stats().commands_refused as well. ReadJointState reports a stale state as usual.
//
// One roscpp node per process: the first Connect() calls ros::init with the config's
// master and ip; later ones reuse it (a different master_uri then is an error).
#pragma once

#include <memory>
#include <string>

#include "robot/pr2_driver.h"
#include "robot/ros/ros_config.h"

namespace assistopt::robot::ros1 {

struct RosDriverStats {
  long long states_received = 0;  // /joint_states messages taken
  long long states_rejected = 0;  // messages lacking an arm joint or inconsistent
  long long commands_sent = 0;
  long long commands_refused = 0;  // not sent: safe stop, failed publish, or Pr2Driver refused
  std::string last_state_error;    // why the last message was rejected
};

// The last follow_joint_trajectory goal of an arm (command_interface "action").
struct GoalOutcome {
  bool sent = false;   // a goal was sent
  bool done = false;   // the server finished it (succeeded, aborted, preempted, rejected)
  std::string state;   // actionlib: PENDING, ACTIVE, SUCCEEDED, ABORTED, PREEMPTED, ...
  int error_code = 0;  // control_msgs result: 0 SUCCESSFUL, -2 INVALID_JOINTS, -5 GOAL_TOL...
  std::string error_string;
};

class RosPr2Driver final : public Pr2Driver {
 public:
  // Contacts the master (bounded by master_timeout), subscribes and advertises, then
  // waits for the first /joint_states (first_state_timeout) and for a subscriber on both
  // arm command topics (subscriber_timeout; the first messages would be dropped
  // otherwise). Returns null and the reason when any of it fails. Throws
  // std::invalid_argument on an invalid config.
  static std::unique_ptr<RosPr2Driver> Connect(const Pr2Model& model, const RosConfig& config,
                                               std::string* error);
  ~RosPr2Driver() override;

  // Seconds on the steady clock since the process's first driver (not ROS time).
  double Now() const override;
  void Wait(double seconds) override;  // sleeps

  const RosConfig& config() const;
  bool stopped() const;
  std::string stop_reason() const;
  void ClearStop();
  RosDriverStats stats() const;
  // Whether this build has follow_joint_trajectory (control_msgs generated, actionlib).
  static bool HasActionInterface();
  GoalOutcome LastGoal(Arm arm) const;
  // Waits up to `timeout` s for the last goal to finish; false on timeout or none sent.
  bool WaitForGoal(Arm arm, double timeout, GoalOutcome* outcome = nullptr);

 protected:
  JointState LatestJointState() override;
  // The last kJointStateHistory /joint_states taken (stamped at receipt).
  std::vector<JointState> JointStatesSince(double since) override;
  bool SendArmCommand(Arm arm, const ArmVector& target, double duration,
                      std::string* error) override;
  void OnCommandRefused(Arm arm, const std::string& reason) override;
  // The box as last received, stamped on receipt of the pose (Pr2Driver checks the age).
  bool ReadObjectBox(ObjectBox* box, std::string* error) override;
  bool ReadCameraImage(RgbImage* image, std::string* error) override;
  // Publishes the request and waits (faucet_timeout) for the faucet state sent after it;
  // false unless that state equals the request (the node republishes the old state when
  // the toggle did not happen).
  bool WriteFaucet(bool on, std::string* error) override;
  // False when nobody subscribes the gripper topic (there is no ack beyond that).
  bool WriteGripper(Arm arm, bool open, std::string* error) override;

 private:
  struct Impl;
  RosPr2Driver(const Pr2Model& model, const RosConfig& config);
  std::unique_ptr<Impl> impl_;
};

}  // namespace assistopt::robot::ros1
