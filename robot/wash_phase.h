// The phases of the washing task (paper section 4): the robot, its simulator and the
// washing loop all speak of them, so the enum lives with the driver seam.
#pragma once

#include <string>

namespace assistopt::robot {

enum class WashPhase { kIdle, kRinse, kScrub };

// "idle", "rinse", "scrub".
const char* ToString(WashPhase phase);
// Inverse of ToString; throws std::invalid_argument naming the text otherwise.
WashPhase ParseWashPhase(const std::string& text);

}  // namespace assistopt::robot
