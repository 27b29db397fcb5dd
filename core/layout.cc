#include "core/layout.h"

#include <set>
#include <sstream>
#include <stdexcept>

namespace assistopt::core {

Layout::Layout(std::vector<std::string> s_robot, std::vector<std::string> s_obj,
               std::vector<std::string> u, std::string p)
    : s_robot_size_(static_cast<int>(s_robot.size())),
      s_obj_size_(static_cast<int>(s_obj.size())),
      u_size_(static_cast<int>(u.size())) {
  if (u.empty()) throw std::invalid_argument("layout: u must have at least one dimension");
  for (auto* group : {&s_robot, &s_obj, &u})
    names_.insert(names_.end(), group->begin(), group->end());
  names_.push_back(std::move(p));
  std::set<std::string> seen;
  for (const auto& name : names_) {
    if (name.empty()) throw std::invalid_argument("layout: empty dimension name");
    if (!seen.insert(name).second)
      throw std::invalid_argument("layout: repeated dimension name '" + name + "'");
  }
}

Layout Layout::Toy2d() {
  return Layout({"agent_x", "agent_y"}, {"obstacle_x", "obstacle_y"}, {"u_x", "u_y"}, "p");
}

Layout Layout::Washing() {
  static const char* kJoints[] = {"shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex",
                                  "forearm_roll", "wrist_flex",    "wrist_roll"};
  std::vector<std::string> torques, angles;
  for (const char* side : {"r", "l"}) {
    for (const char* joint : kJoints) {
      torques.push_back(std::string("tau_") + side + "_" + joint);
      angles.push_back(std::string("q_") + side + "_" + joint);
    }
  }
  std::vector<std::string> box = {"box_x",  "box_y",  "box_z",     "box_qw",    "box_qx",
                                  "box_qy", "box_qz", "box_depth", "box_width", "box_height"};
  return Layout(torques, box, angles, "p");
}

int Layout::IndexOf(const std::string& name) const {
  for (int i = 0; i < dim(); ++i) {
    if (names_[i] == name) return i;
  }
  return -1;
}

std::vector<std::string> Layout::s_robot_names() const {
  return {names_.begin(), names_.begin() + s_robot_size_};
}
std::vector<std::string> Layout::s_obj_names() const {
  return {names_.begin() + s_robot_size_, names_.begin() + s_dim()};
}
std::vector<std::string> Layout::u_names() const {
  return {names_.begin() + s_dim(), names_.begin() + s_dim() + u_size_};
}

std::string Layout::Describe() const {
  std::ostringstream os;
  auto list = [&](const char* label, const std::vector<std::string>& v) {
    os << label << "=[";
    for (size_t i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
    os << "] ";
  };
  list("s_robot", s_robot_names());
  list("s_obj", s_obj_names());
  list("u", u_names());
  os << "p=" << p_name();
  return os.str();
}

}  // namespace assistopt::core
