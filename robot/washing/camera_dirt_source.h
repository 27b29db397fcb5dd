// The scrub references' dirty point from the robot's own head camera (paper 4.3: "the
// dirty point detected from the image"): every call reads the camera image and the object
// box through the driver and runs DetectDirt on them. A refused read or a detection that
// finds nothing returns nullopt, and PhaseReferences keeps its previous point.
#pragma once

#include <string>

#include "robot/pr2_driver.h"
#include "robot/washing/dirt_detector.h"
#include "robot/washing/references.h"

namespace assistopt::robot::washing {

struct DirtSourceStats {
  int calls = 0;
  int found = 0;
  int refused = 0;          // the driver refused the image or the box (stale, missing)
  double seconds = 0;       // wall time of reads and detections
  std::string last_reason;  // why the last call found nothing
};

// `driver` (and `stats`, when given) must outlive the returned source. Throws
// std::invalid_argument on invalid detector options.
DirtSource CameraDirtSource(Pr2Driver& driver, const DirtDetectorOptions& options = {},
                            DirtSourceStats* stats = nullptr);

}  // namespace assistopt::robot::washing
