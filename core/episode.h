// One recorded run and a set of them (paper: the (s_t, u_t, p_t) sequences).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/layout.h"

namespace assistopt::core {

// Row t is x_t = (s_t, u_t, p_t) in the Layout's order, physical units.
// Row-major so that one step is contiguous.
using StepMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Episode {
  StepMatrix x;                              // T x layout.dim()
  std::string task;                          // e.g. "toy2d", "rinse", "scrub"
  std::string object;                        // e.g. "round_plate"; empty for the toy
  long long seed = 0;                        // seed of the run that produced it
  std::string outcome;                       // e.g. "success", "touch", "timeout"
  std::map<std::string, std::string> extra;  // free-form metadata, kept on round trip

  int length() const { return static_cast<int>(x.rows()); }
};

struct Dataset {
  Layout layout;
  std::vector<Episode> episodes;

  // Throws std::invalid_argument naming the episode, step and column when an
  // episode has the wrong width, a non-finite value, or p outside [0, 1].
  void Validate() const;
  long long TotalSteps() const;
};

}  // namespace assistopt::core
