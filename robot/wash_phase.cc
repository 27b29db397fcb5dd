#include "robot/wash_phase.h"

#include <stdexcept>

namespace assistopt::robot {

const char* ToString(WashPhase phase) {
  switch (phase) {
    case WashPhase::kRinse:
      return "rinse";
    case WashPhase::kScrub:
      return "scrub";
    case WashPhase::kIdle:
      break;
  }
  return "idle";
}

WashPhase ParseWashPhase(const std::string& text) {
  if (text == "rinse") return WashPhase::kRinse;
  if (text == "scrub") return WashPhase::kScrub;
  if (text == "idle") return WashPhase::kIdle;
  throw std::invalid_argument("phase '" + text + "' is not one of rinse, scrub, idle");
}

}  // namespace assistopt::robot
