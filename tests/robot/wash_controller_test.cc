// Tests of robot/washing/wash_controller (issue 11).
#include "robot/washing/wash_controller.h"
