// Configuration of the ROS 1 backend: topic names, the 14 arm joint names and the
// timeouts. The defaults are the real PR2's (docs/pr2_interface.md sec. 1.1, 1.4);
// config/pr2.json holds the same values as a file. No ROS types appear here.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "robot/pr2_driver.h"
#include "robot/pr2_model.h"

namespace assistopt::robot::ros1 {

// Topics and their message types. Arm state and commands are the PR2's own; the
// washing-task extras (object, camera, faucet, gripper) are this project's choice,
// because the PR2 has no such topics (its perception and the sink are site specific).
struct RosTopics {
  // sensor_msgs/JointState, every PR2 joint in no promised order, 100 Hz on the robot.
  std::string joint_states = "/joint_states";
  // trajectory_msgs/JointTrajectory to the JointTrajectoryActionController, right then left.
  std::array<std::string, 2> arm_command = {"/r_arm_controller/command",
                                            "/l_arm_controller/command"};
  // control_msgs/FollowJointTrajectoryAction namespaces (used when command_interface is
  // "action"; what jsk_pr2eus drives the PR2 with).
  std::array<std::string, 2> follow_joint_trajectory = {
      "/r_arm_controller/follow_joint_trajectory", "/l_arm_controller/follow_joint_trajectory"};
  // geometry_msgs/PoseStamped: box centre and orientation in base_footprint.
  std::string object_pose = "/assistopt/object/pose";
  // geometry_msgs/Vector3Stamped: box size (depth x, width y, height z), m; latched.
  std::string object_size = "/assistopt/object/size";
  // sensor_msgs/Image, encoding rgb8 (bgr8 accepted): top view of the dish.
  std::string camera_image = "/assistopt/camera/image";
  // std_msgs/Bool: request the water on (true) / off (false).
  std::string faucet_command = "/assistopt/faucet/command";
  // std_msgs/Bool, latched: the faucet's state, republished after every request.
  std::string faucet_state = "/assistopt/faucet/state";
  // std_msgs/Bool per hand, true = open (the PR2's own gripper_action is not used).
  std::array<std::string, 2> gripper_command = {"/assistopt/r_gripper/command",
                                                "/assistopt/l_gripper/command"};
};

struct RosConfig {
  std::string node_name = "assistopt_pr2_driver";  // ROS node name (made anonymous)
  std::string master_uri;  // e.g. http://127.0.0.1:11311; empty: $ROS_MASTER_URI
  std::string ip;          // this host's address for peers; empty: $ROS_IP / $ROS_HOSTNAME
  RosTopics topics;
  // "topic": JointTrajectory on arm_command (default, Debian packages it); "action":
  // goals to follow_joint_trajectory (the project's own control_msgs, same MD5 sums).
  std::string command_interface = "topic";
  // The 14 arm joints as named in /joint_states and the commands, right 0..6, left 7..13
  // (controller order, pr2_arm_controllers.yaml).
  std::array<std::string, kNumArmJoints> joint_names = DefaultJointNames();

  double master_timeout = 2.0;       // s: contacting the master (also roscpp's retry limit)
  double first_state_timeout = 5.0;  // s: Connect waits this long for the first /joint_states
  double subscriber_timeout = 3.0;   // s: Connect waits this long for both command subscribers
  double state_timeout = 0.5;        // s: older joint states are refused (DriverOptions)
  double min_duration = 0.05;        // s: shortest command duration (DriverOptions)
  double object_timeout = 1.0;       // s: older object poses are refused (box_timeout)
  double camera_timeout = 2.0;       // s: older images are refused (image_timeout)
  double faucet_timeout = 2.0;       // s: SetFaucet waits this long for the state reply

  static std::array<std::string, kNumArmJoints> DefaultJointNames();
  // The Pr2Driver checks with these timeouts (object -> box_timeout, camera ->
  // image_timeout); max_duration and limit_margin keep their defaults.
  DriverOptions driver_options() const {
    DriverOptions o;
    o.state_timeout = state_timeout;
    o.min_duration = min_duration;
    o.box_timeout = object_timeout;
    o.image_timeout = camera_timeout;
    return o;
  }
  bool IsValid(std::string* error) const;
};

// Reads a JSON config (every key optional; unknown keys are errors). Throws
// std::runtime_error naming the file, the field and the value.
RosConfig LoadRosConfig(const std::string& path);
// The config as JSON text (what LoadRosConfig reads).
std::string RosConfigToJson(const RosConfig& config);

// Picks the 14 arm joints out of a /joint_states message by name. `index` caches the
// positions found last time (checked, so any order and any extra joints work).
// position/velocity/effort must have one entry per name (velocity and effort may be
// empty: zeros, and *partial is set). False, with the missing names, when an arm joint is
// absent or the arrays are inconsistent; `out` is then unchanged.
class JointStatePicker {
 public:
  explicit JointStatePicker(const std::array<std::string, kNumArmJoints>& joint_names);
  bool Pick(const std::vector<std::string>& names, const std::vector<double>& position,
            const std::vector<double>& velocity, const std::vector<double>& effort, JointState* out,
            std::string* error = nullptr, bool* partial = nullptr);

 private:
  std::array<std::string, kNumArmJoints> names_;
  std::array<int, kNumArmJoints> index_;
};

}  // namespace assistopt::robot::ros1
