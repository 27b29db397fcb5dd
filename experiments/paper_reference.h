// The paper's published numbers that the reports print beside the measured ones, in one
// place (Wakabayashi et al., Advanced Robotics 2024).
#pragma once

#include <array>
#include <map>
#include <string>

namespace assistopt::experiments {

// Table 1 (the 2-D path planning game): reach-goal rate, avoid-obstacle rate and average
// steps per condition (no_bp, bp_u, bp_p, bp_up).
inline const std::map<std::string, std::array<double, 3>> kPaperPathPlanning = {
    {"no_bp", {0.88, 0.55, 54}},
    {"bp_u", {1.00, 0.62, 48}},
    {"bp_p", {0.76, 0.50, 147}},
    {"bp_up", {0.98, 0.90, 74}}};

}  // namespace assistopt::experiments
