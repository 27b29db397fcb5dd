// PNG figures of a washing episode (cairo): camera frames side by side, and the 14
// efforts over time in two panels (right arm, left arm) with the steps where p = 1
// (the person's pushes) shaded.
#pragma once

#include <string>
#include <vector>

#include "core/episode.h"
#include "robot/pr2_driver.h"

namespace assistopt::robot::washing {

// Throws std::runtime_error naming the path when cairo cannot write it.
void WriteRgbPng(const RgbImage& image, const std::string& path);
void WriteFramesPng(const std::vector<RgbImage>& frames, const std::vector<int>& steps,
                    const std::string& path);
void WriteEffortsPng(const core::Episode& episode, double period, const std::string& title,
                     const std::string& path);

}  // namespace assistopt::robot::washing
