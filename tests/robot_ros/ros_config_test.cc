#include "robot/ros/ros_config.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

namespace assistopt::robot::ros1 {
namespace {

TEST(RosConfig, DefaultsAreTheRealPr2s) {
  const RosConfig c;
  std::string error;
  EXPECT_TRUE(c.IsValid(&error)) << error;
  EXPECT_EQ(c.topics.joint_states, "/joint_states");
  EXPECT_EQ(c.topics.arm_command[0], "/r_arm_controller/command");
  EXPECT_EQ(c.topics.arm_command[1], "/l_arm_controller/command");
  EXPECT_EQ(c.joint_names[0], "r_shoulder_pan_joint");
  EXPECT_EQ(c.joint_names[6], "r_wrist_roll_joint");
  EXPECT_EQ(c.joint_names[7], "l_shoulder_pan_joint");
  EXPECT_EQ(c.joint_names[13], "l_wrist_roll_joint");
  EXPECT_DOUBLE_EQ(c.driver_options().state_timeout, DriverOptions{}.state_timeout);
}

TEST(RosConfig, TheShippedFileHoldsTheDefaults) {
  const RosConfig c = LoadRosConfig(ASSISTOPT_SOURCE_DIR "/robot/ros/config/pr2.json");
  EXPECT_EQ(RosConfigToJson(c), RosConfigToJson(RosConfig{}));
}

class RosConfigFile : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    path_ = std::filesystem::temp_directory_path() /
            ("assistopt_ros_config_" + std::to_string(::getpid()) + ".json");
    std::ofstream(path_) << text;
    return path_.string();
  }
  ~RosConfigFile() override {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  std::filesystem::path path_;
};

TEST_F(RosConfigFile, OverridesTopicsJointsAndTimeouts) {
  const RosConfig c = LoadRosConfig(
      Write(R"({"topics": {"joint_states": "/robot/joint_states", "arm_command": {"left": "/l"}},
                "timeouts": {"state": 0.25}})"));
  EXPECT_EQ(c.topics.joint_states, "/robot/joint_states");
  EXPECT_EQ(c.topics.arm_command[0], "/r_arm_controller/command");
  EXPECT_EQ(c.topics.arm_command[1], "/l");
  EXPECT_DOUBLE_EQ(c.state_timeout, 0.25);
  EXPECT_EQ(RosConfigToJson(LoadRosConfig(Write(RosConfigToJson(c)))), RosConfigToJson(c));
}

TEST_F(RosConfigFile, RejectsUnknownKeysAndBadValuesNamingTheField) {
  try {
    LoadRosConfig(Write(R"({"topics": {"joint_state": "/x"}})"));
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("topics.joint_state"), std::string::npos) << e.what();
  }
  try {
    LoadRosConfig(Write(R"({"timeouts": {"state": -1}})"));
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("state_timeout"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadRosConfig(Write(R"({"joints": {"right": ["a", "b"]}})")), std::runtime_error);
  EXPECT_THROW(LoadRosConfig(Write("{ not json")), std::runtime_error);
  EXPECT_THROW(LoadRosConfig("/nonexistent/pr2.json"), std::runtime_error);
}

// A /joint_states message as the PR2 sends it: every joint, in some order.
struct Message {
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

Message ShuffledMessage(const JointState& truth, unsigned seed) {
  const RosConfig c;
  Message m;
  for (const char* extra : {"torso_lift_joint", "head_pan_joint", "r_gripper_joint",
                            "fl_caster_rotation_joint", "laser_tilt_mount_joint"}) {
    m.name.push_back(extra);
    m.position.push_back(100.0);
    m.velocity.push_back(100.0);
    m.effort.push_back(100.0);
  }
  for (int i = 0; i < kNumArmJoints; ++i) {
    m.name.push_back(c.joint_names[i]);
    m.position.push_back(truth.position[i]);
    m.velocity.push_back(truth.velocity[i]);
    m.effort.push_back(truth.effort[i]);
  }
  std::vector<size_t> order(m.name.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  Message s;
  for (size_t i : order) {
    s.name.push_back(m.name[i]);
    s.position.push_back(m.position[i]);
    s.velocity.push_back(m.velocity[i]);
    s.effort.push_back(m.effort[i]);
  }
  return s;
}

TEST(JointStatePicker, PicksTheArmJointsByNameInAnyOrder) {
  JointState truth;
  for (int i = 0; i < kNumArmJoints; ++i) {
    truth.position[i] = 0.1 * i;
    truth.velocity[i] = -0.01 * i;
    truth.effort[i] = 1.0 + i;
  }
  JointStatePicker picker(RosConfig::DefaultJointNames());
  for (unsigned seed = 1; seed <= 20; ++seed) {  // the cached index must follow the order
    const Message m = ShuffledMessage(truth, seed);
    JointState s;
    std::string error;
    bool partial = true;
    ASSERT_TRUE(picker.Pick(m.name, m.position, m.velocity, m.effort, &s, &error, &partial))
        << error;
    EXPECT_FALSE(partial);
    EXPECT_EQ(s.position, truth.position) << seed;
    EXPECT_EQ(s.velocity, truth.velocity) << seed;
    EXPECT_EQ(s.effort, truth.effort) << seed;
  }
}

TEST(JointStatePicker, ReportsMissingArmJointsAndInconsistentArrays) {
  JointState truth;
  Message m = ShuffledMessage(truth, 3);
  const auto it = std::find(m.name.begin(), m.name.end(), "l_elbow_flex_joint");
  *it = "l_elbow_flex";
  JointStatePicker picker(RosConfig::DefaultJointNames());
  JointState s;
  s.stamp = 7;
  std::string error;
  EXPECT_FALSE(picker.Pick(m.name, m.position, m.velocity, m.effort, &s, &error));
  EXPECT_NE(error.find("l_elbow_flex_joint"), std::string::npos) << error;
  EXPECT_EQ(s.stamp, 7);  // untouched

  m = ShuffledMessage(truth, 3);
  m.effort.pop_back();
  EXPECT_FALSE(picker.Pick(m.name, m.position, m.velocity, m.effort, &s, &error));
  EXPECT_NE(error.find("efforts"), std::string::npos) << error;

  m = ShuffledMessage(truth, 3);
  bool partial = false;
  EXPECT_TRUE(picker.Pick(m.name, m.position, {}, {}, &s, &error, &partial)) << error;
  EXPECT_TRUE(partial);
}

}  // namespace
}  // namespace assistopt::robot::ros1
