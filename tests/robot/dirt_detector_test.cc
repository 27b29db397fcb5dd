// Tests of robot/washing/dirt_detector (issue 10).
#include "robot/washing/dirt_detector.h"
