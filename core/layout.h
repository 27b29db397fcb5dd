// Which dimensions of x = (s, u, p) are what (paper section 2.1).
//
// x is laid out as [s_robot | s_obj | u | p]: s = (s_robot, s_obj) is the state,
// u the control input, p the assistance rate (one dimension, 0 <= p <= 1).
// Toy game: s_robot = agent xy, s_obj = obstacle xy, u = velocity (7 dims).
// Washing: s_robot = 14 joint torques, s_obj = 10 bounding-box numbers,
// u = 14 joint angles (39 dims).
#pragma once

#include <string>
#include <vector>

namespace assistopt::core {

struct Range {
  int begin = 0;
  int size = 0;
  int end() const { return begin + size; }
};

class Layout {
 public:
  Layout() = default;
  // Throws std::invalid_argument when a name is empty or repeated, or u is empty.
  Layout(std::vector<std::string> s_robot, std::vector<std::string> s_obj,
         std::vector<std::string> u, std::string p = "p");

  static Layout Toy2d();
  static Layout Washing();

  int dim() const { return static_cast<int>(names_.size()); }
  int s_dim() const { return s_robot_size_ + s_obj_size_; }
  int u_dim() const { return u_size_; }
  Range s_robot() const { return {0, s_robot_size_}; }
  Range s_obj() const { return {s_robot_size_, s_obj_size_}; }
  Range s() const { return {0, s_dim()}; }
  Range u() const { return {s_dim(), u_size_}; }
  int p_index() const { return dim() - 1; }

  // All names in x order; the column names of a dataset CSV.
  const std::vector<std::string>& names() const { return names_; }
  // Index of a name, or -1.
  int IndexOf(const std::string& name) const;

  bool operator==(const Layout& other) const {
    return names_ == other.names_ && s_robot_size_ == other.s_robot_size_ &&
           s_obj_size_ == other.s_obj_size_ && u_size_ == other.u_size_;
  }
  bool operator!=(const Layout& other) const { return !(*this == other); }

  // "s_robot=[..] s_obj=[..] u=[..] p=.." for error messages.
  std::string Describe() const;

  std::vector<std::string> s_robot_names() const;
  std::vector<std::string> s_obj_names() const;
  std::vector<std::string> u_names() const;
  const std::string& p_name() const { return names_.back(); }

 private:
  std::vector<std::string> names_;
  int s_robot_size_ = 0;
  int s_obj_size_ = 0;
  int u_size_ = 0;
};

}  // namespace assistopt::core
