// Tests of the head camera (robot/sim/camera.h).
#include "robot/sim/camera.h"
