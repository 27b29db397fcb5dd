// The box every commanded control must respect (paper: u_min^threshold, u_max^threshold):
// per dimension lower <= u <= upper, infinite ends allowed. Its own header so a task
// (the toy game's control limits, say) can state its box without the optimiser seam.
#pragma once

#include <Eigen/Core>
#include <string>

namespace assistopt::core {

struct Box {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;

  int size() const { return static_cast<int>(lower.size()); }
  // True when both ends have `n` entries, no NaN, and lower <= upper everywhere.
  bool IsValid(int n, std::string* error) const;
  // Clamps u into the box in place (NaN entries become the box centre).
  void Project(Eigen::Ref<Eigen::VectorXd> u) const;
  bool Contains(const Eigen::Ref<const Eigen::VectorXd>& u, double tolerance = 0.0) const;
};

}  // namespace assistopt::core
