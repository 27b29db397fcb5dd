// Serves any Pr2Driver backend on the PR2's ROS 1 topics (what assistopt_pr2_sim runs):
// the backend's joint state on /joint_states, its object box, camera image and faucet
// on the RosTopics of ros_config.h, and /{r,l}_arm_controller/command into
// Pr2Driver::CommandArm. The backend's clock is advanced with Wait() so that it keeps
// up with the wall clock (times real_time_factor).
//
// Like the PR2's JointTrajectoryActionController, a command's joints are matched by
// name (a message lacking one of the arm's 7 joints is rejected, INVALID_JOINTS); only
// the last point is used (target = its positions, duration = its time_from_start) and
// header.stamp is ignored (treated as 0, "start now"). A command the backend's CommandArm
// refuses (stale state, ...) is logged and counted, and not echoed; each command accepted
// is republished after clamping on "<command topic>/echo" (a simulator-only diagnostic,
// stamped on receipt) so tests can see what the robot side did and when.
//
// When built with control_msgs (ASSISTOPT_ROS_ACTION), /{r,l}_arm_controller/
// follow_joint_trajectory is served too: a goal is executed like a command (a new goal or
// a topic command preempts it) and finishes as in ServerOptions::goal_tolerance.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "robot/pr2_driver.h"
#include "robot/ros/ros_config.h"

namespace assistopt::robot::ros1 {

struct ServerOptions {
  RosConfig config;               // topics and joint names (node_name "assistopt_pr2_sim")
  double state_rate = 100.0;      // Hz, /joint_states (the PR2's joint_state_publish_rate)
  double box_rate = 20.0;         // Hz, object pose (size is latched, sent with it)
  double image_rate = 2.0;        // Hz, camera image
  double backend_step = 0.002;    // s of backend time per Wait() call (the simulator's dt)
  double real_time_factor = 1.0;  // backend seconds per wall second
  bool extra_joints = true;       // also list the PR2's other joints (zeros), as the robot does
  bool shuffle_joints = false;    // a new random joint order in every /joint_states message
  unsigned long long seed = 1;    // for the shuffle
  // follow_joint_trajectory defaults (pr2_arm_controllers.yaml): a goal succeeds when every
  // joint is within goal_tolerance of the end point, and aborts with
  // GOAL_TOLERANCE_VIOLATED when it is not by goal_time_tolerance after the end.
  double goal_tolerance = 0.02;      // rad (goal's own position tolerances win if > 0)
  double goal_time_tolerance = 0.6;  // s (the goal's own wins if > 0)
  // Testing faults: stop publishing /joint_states after this many wall seconds (< 0: never).
  double stop_states_after = -1.0;
  bool IsValid(std::string* error) const;
};

struct ServerStats {
  long long states_published = 0;
  long long commands_accepted = 0;
  long long commands_rejected = 0;  // wrong joints, no points, non-finite values
  long long commands_clamped = 0;
  long long commands_refused = 0;  // well-formed, but the backend's CommandArm refused it
  long long faucet_requests = 0;
  long long faucet_failures = 0;  // the backend's SetFaucet returned false
};

class Pr2RosServer {
 public:
  // Throws std::invalid_argument on bad options.
  Pr2RosServer(Pr2Driver& backend, const ServerOptions& options);
  ~Pr2RosServer();
  Pr2RosServer(const Pr2RosServer&) = delete;
  Pr2RosServer& operator=(const Pr2RosServer&) = delete;

  // Connects (master check bounded by master_timeout), then serves until *stop becomes
  // true or roscpp shuts down. False and the reason when the master does not answer.
  bool Run(const std::atomic<bool>& stop, std::string* error);
  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The PR2's other joints as the robot lists them in /joint_states (casters, torso, head,
// laser tilt, grippers).
const std::vector<std::string>& OtherPr2JointNames();

}  // namespace assistopt::robot::ros1
