#include "robot/ros/ros_config.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/message.h"

namespace assistopt::robot::ros1 {

std::array<std::string, kNumArmJoints> RosConfig::DefaultJointNames() {
  std::array<std::string, kNumArmJoints> n;
  for (int a = 0; a < 2; ++a)
    for (int j = 0; j < kArmDof; ++j) n[7 * a + j] = JointName(static_cast<Arm>(a), j);
  return n;
}

bool RosConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  const std::pair<const char*, double> positive[] = {{"master_timeout", master_timeout},
                                                     {"first_state_timeout", first_state_timeout},
                                                     {"subscriber_timeout", subscriber_timeout},
                                                     {"state_timeout", state_timeout},
                                                     {"min_duration", min_duration},
                                                     {"object_timeout", object_timeout},
                                                     {"camera_timeout", camera_timeout},
                                                     {"faucet_timeout", faucet_timeout}};
  for (const auto& [name, v] : positive)
    if (!(v > 0) || !std::isfinite(v))
      return fail(std::string(name) + " = " + core::NumberText(v) + " s must be > 0");
  if (node_name.empty()) return fail("node_name is empty");
  if (command_interface != "topic" && command_interface != "action")
    return fail("command_interface = '" + command_interface + "' must be 'topic' or 'action'");
  const std::pair<const char*, const std::string*> topics[] = {
      {"joint_states", &this->topics.joint_states},
      {"arm_command.right", &this->topics.arm_command[0]},
      {"arm_command.left", &this->topics.arm_command[1]},
      {"follow_joint_trajectory.right", &this->topics.follow_joint_trajectory[0]},
      {"follow_joint_trajectory.left", &this->topics.follow_joint_trajectory[1]},
      {"object_pose", &this->topics.object_pose},
      {"object_size", &this->topics.object_size},
      {"camera_image", &this->topics.camera_image},
      {"faucet_command", &this->topics.faucet_command},
      {"faucet_state", &this->topics.faucet_state},
      {"gripper_command.right", &this->topics.gripper_command[0]},
      {"gripper_command.left", &this->topics.gripper_command[1]}};
  for (const auto& [name, t] : topics)
    if (t->empty()) return fail(std::string("topic ") + name + " is empty");
  for (int i = 0; i < kNumArmJoints; ++i) {
    if (joint_names[i].empty()) return fail("joint name " + std::to_string(i) + " is empty");
    for (int k = 0; k < i; ++k)
      if (joint_names[k] == joint_names[i])
        return fail("joint name '" + joint_names[i] + "' appears twice");
  }
  return true;
}

namespace {

using nlohmann::json;

json ToJson(const RosConfig& c) {
  json j;
  j["node_name"] = c.node_name;
  j["master_uri"] = c.master_uri;
  j["ip"] = c.ip;
  j["command_interface"] = c.command_interface;
  const RosTopics& t = c.topics;
  j["topics"] = {
      {"joint_states", t.joint_states},
      {"arm_command", {{"right", t.arm_command[0]}, {"left", t.arm_command[1]}}},
      {"follow_joint_trajectory",
       {{"right", t.follow_joint_trajectory[0]}, {"left", t.follow_joint_trajectory[1]}}},
      {"object_pose", t.object_pose},
      {"object_size", t.object_size},
      {"camera_image", t.camera_image},
      {"faucet_command", t.faucet_command},
      {"faucet_state", t.faucet_state},
      {"gripper_command", {{"right", t.gripper_command[0]}, {"left", t.gripper_command[1]}}}};
  j["joints"] = {
      {"right", std::vector<std::string>(c.joint_names.begin(), c.joint_names.begin() + 7)},
      {"left", std::vector<std::string>(c.joint_names.begin() + 7, c.joint_names.end())}};
  j["timeouts"] = {{"master", c.master_timeout},         {"first_state", c.first_state_timeout},
                   {"subscriber", c.subscriber_timeout}, {"state", c.state_timeout},
                   {"object", c.object_timeout},         {"camera", c.camera_timeout},
                   {"faucet", c.faucet_timeout}};
  j["min_duration"] = c.min_duration;
  return j;
}

// Reads j into the fields of `like` (same shape as ToJson), rejecting unknown keys.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& why) const {
    throw std::runtime_error("ros config " + path_ + ": field '" + field + "': " + why);
  }
  void Object(const json& j, const std::string& field, const std::vector<std::string>& keys) {
    if (!j.is_object()) Fail(field, "must be an object, got " + j.dump());
    for (const auto& [k, v] : j.items()) {
      bool known = false;
      for (const auto& key : keys) known = known || key == k;
      if (!known) Fail(field.empty() ? k : field + "." + k, "unknown key");
    }
  }
  void String(const json& j, const std::string& key, const std::string& field, std::string* out) {
    if (!j.contains(key)) return;
    if (!j[key].is_string()) Fail(field, "must be a string, got " + j[key].dump());
    *out = j[key].get<std::string>();
  }
  void Number(const json& j, const std::string& key, const std::string& field, double* out) {
    if (!j.contains(key)) return;
    if (!j[key].is_number()) Fail(field, "must be a number, got " + j[key].dump());
    *out = j[key].get<double>();
  }
  void Pair(const json& j, const std::string& key, const std::string& field,
            std::array<std::string, 2>* out) {
    if (!j.contains(key)) return;
    Object(j[key], field, {"right", "left"});
    String(j[key], "right", field + ".right", &(*out)[0]);
    String(j[key], "left", field + ".left", &(*out)[1]);
  }

 private:
  std::string path_;
};

}  // namespace

std::string RosConfigToJson(const RosConfig& config) { return ToJson(config).dump(2) + "\n"; }

RosConfig LoadRosConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("ros config " + path + ": cannot open");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error("ros config " + path + ": not valid JSON: " + e.what());
  }
  Reader r(path);
  RosConfig c;
  r.Object(j, "",
           {"node_name", "master_uri", "ip", "command_interface", "topics", "joints", "timeouts",
            "min_duration"});
  r.String(j, "command_interface", "command_interface", &c.command_interface);
  r.String(j, "node_name", "node_name", &c.node_name);
  r.String(j, "master_uri", "master_uri", &c.master_uri);
  r.String(j, "ip", "ip", &c.ip);
  if (j.contains("topics")) {
    const json& t = j["topics"];
    r.Object(t, "topics",
             {"joint_states", "arm_command", "follow_joint_trajectory", "object_pose",
              "object_size", "camera_image", "faucet_command", "faucet_state", "gripper_command"});
    r.String(t, "joint_states", "topics.joint_states", &c.topics.joint_states);
    r.Pair(t, "arm_command", "topics.arm_command", &c.topics.arm_command);
    r.Pair(t, "follow_joint_trajectory", "topics.follow_joint_trajectory",
           &c.topics.follow_joint_trajectory);
    r.String(t, "object_pose", "topics.object_pose", &c.topics.object_pose);
    r.String(t, "object_size", "topics.object_size", &c.topics.object_size);
    r.String(t, "camera_image", "topics.camera_image", &c.topics.camera_image);
    r.String(t, "faucet_command", "topics.faucet_command", &c.topics.faucet_command);
    r.String(t, "faucet_state", "topics.faucet_state", &c.topics.faucet_state);
    r.Pair(t, "gripper_command", "topics.gripper_command", &c.topics.gripper_command);
  }
  if (j.contains("joints")) {
    const json& jj = j["joints"];
    r.Object(jj, "joints", {"right", "left"});
    for (int a = 0; a < 2; ++a) {
      const char* side = a == 0 ? "right" : "left";
      if (!jj.contains(side)) continue;
      const std::string field = std::string("joints.") + side;
      const json& list = jj[side];
      if (!list.is_array() || list.size() != kArmDof)
        r.Fail(field, "must be a list of 7 joint names, got " + list.dump());
      for (int i = 0; i < kArmDof; ++i) {
        if (!list[i].is_string()) r.Fail(field, "entry " + std::to_string(i) + " is not a string");
        c.joint_names[7 * a + i] = list[i].get<std::string>();
      }
    }
  }
  if (j.contains("timeouts")) {
    const json& t = j["timeouts"];
    r.Object(t, "timeouts",
             {"master", "first_state", "subscriber", "state", "object", "camera", "faucet"});
    r.Number(t, "master", "timeouts.master", &c.master_timeout);
    r.Number(t, "first_state", "timeouts.first_state", &c.first_state_timeout);
    r.Number(t, "subscriber", "timeouts.subscriber", &c.subscriber_timeout);
    r.Number(t, "state", "timeouts.state", &c.state_timeout);
    r.Number(t, "object", "timeouts.object", &c.object_timeout);
    r.Number(t, "camera", "timeouts.camera", &c.camera_timeout);
    r.Number(t, "faucet", "timeouts.faucet", &c.faucet_timeout);
  }
  r.Number(j, "min_duration", "min_duration", &c.min_duration);
  std::string error;
  if (!c.IsValid(&error)) throw std::runtime_error("ros config " + path + ": " + error);
  return c;
}

JointStatePicker::JointStatePicker(const std::array<std::string, kNumArmJoints>& joint_names)
    : names_(joint_names) {
  index_.fill(-1);
}

bool JointStatePicker::Pick(const std::vector<std::string>& names,
                            const std::vector<double>& position,
                            const std::vector<double>& velocity, const std::vector<double>& effort,
                            JointState* out, std::string* error, bool* partial) {
  const size_t n = names.size();
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (position.size() != n)
    return fail("/joint_states has " + std::to_string(n) + " names but " +
                std::to_string(position.size()) + " positions");
  if (!velocity.empty() && velocity.size() != n)
    return fail("/joint_states has " + std::to_string(n) + " names but " +
                std::to_string(velocity.size()) + " velocities");
  if (!effort.empty() && effort.size() != n)
    return fail("/joint_states has " + std::to_string(n) + " names but " +
                std::to_string(effort.size()) + " efforts");
  std::string missing;
  for (int i = 0; i < kNumArmJoints; ++i) {
    const int k = index_[i];
    if (k >= 0 && static_cast<size_t>(k) < n && names[k] == names_[i]) continue;  // cached
    index_[i] = -1;
    for (size_t m = 0; m < n; ++m) {
      if (names[m] == names_[i]) {
        index_[i] = static_cast<int>(m);
        break;
      }
    }
    if (index_[i] < 0) missing += (missing.empty() ? "" : ", ") + names_[i];
  }
  if (!missing.empty()) return fail("/joint_states lacks arm joints: " + missing);
  JointState s = *out;
  for (int i = 0; i < kNumArmJoints; ++i) {
    const int k = index_[i];
    s.position[i] = position[k];
    s.velocity[i] = velocity.empty() ? 0.0 : velocity[k];
    s.effort[i] = effort.empty() ? 0.0 : effort[k];
  }
  if (!s.position.allFinite() || !s.velocity.allFinite() || !s.effort.allFinite())
    return fail("/joint_states has a non-finite arm value");
  if (partial) *partial = velocity.empty() || effort.empty();
  *out = s;
  return true;
}

}  // namespace assistopt::robot::ros1
