// What the ROS loopback tests share about the driver: the PR2 model the simulator node runs
// and the driver configuration for a test master (no ROS header here: C++17 and C++20 tests
// both include it).
#pragma once

#include "robot/pr2_model.h"
#include "robot/ros/ros_config.h"
#include "tests/robot_ros/ros_test_util.h"

namespace assistopt::robot::ros1::testing {

inline const Pr2Model& NodeModel() {
  static const Pr2Model m([] {
    Pr2ModelOptions o;
    o.torso_lift = 0.2;  // the node's default --torso
    return o;
  }());
  return m;
}

inline RosConfig TestConfig(const RosTestEnv& env) {
  RosConfig c;
  c.master_uri = env.uri();
  c.ip = "127.0.0.1";
  c.first_state_timeout = 15.0;  // the node builds the MuJoCo scene first
  return c;
}

}  // namespace assistopt::robot::ros1::testing
