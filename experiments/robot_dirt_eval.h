// Grading the dirt detector (robot/washing/dirt_detector.h) on the simulator's head
// camera against the simulator's dirt (ground truth): for every object of the paper's
// table and several scenes (dirt layout, dish pose in the hand, recognition noise), one
// image; a detection is a hit when the detected 3-D point lies within the sponge radius
// of a surface cell that still carries dirt. Clean dishes (no dirt) must give "no dirt".
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "robot/washing/dirt_detector.h"

namespace assistopt::experiments {

struct DirtEvalOptions {
  std::string objects = "all";       // "all", "training", "test" or NAME[,NAME...]
  int dirty_scenes_per_object = 13;  // 16 objects x 13 = 208 dirty images
  int clean_scenes_per_object = 4;   // 64 clean images
  unsigned long long first_seed = 1;
  double hit_radius = 0.03;    // m, the sponge radius
  double dirt_level = 0.1;     // a cell with dirt >= this is "remaining dirt"
  double wrist_jitter = 0.15;  // rad, random offset of the right wrist joints (dish pose)
  int figures = 4;             // paper-style figures written (dirt_<object>.png)
  robot::washing::DirtDetectorOptions detector;
  bool IsValid(std::string* error) const;
};

// Writes `out`/dirt.{md,json} and the figures; returns the JSON.
nlohmann::json EvaluateDirtDetection(const DirtEvalOptions& options, const std::string& out,
                                     const nlohmann::json& run_record);

}  // namespace assistopt::experiments
