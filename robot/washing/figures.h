// Camera frames of a washing episode side by side in one PNG (cairo), each labelled with
// its step. Plots of an episode are drawn by matplotlib from the written data instead
// (plots/demo_efforts.py, plots/washing_figures.py).
#pragma once

#include <string>
#include <vector>

#include "robot/pr2_driver.h"

namespace assistopt::robot::washing {

// Written atomically (a temporary file in the same folder, renamed over `path`). Throws
// std::invalid_argument when there is no frame, std::runtime_error naming the path when
// cairo cannot encode it or the file cannot be written.
void WriteFramesPng(const std::vector<RgbImage>& frames, const std::vector<int>& steps,
                    const std::string& path);

}  // namespace assistopt::robot::washing
